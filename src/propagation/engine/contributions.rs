//! The budget by contributor ([`NoiseBudget::contributions`]).
//!
//! Every spectrum and Allan variance of the engine is a sum over the design's sources (the
//! direct, motion and initial-rate terms, linear in the noise PSD) and over pairs of
//! sources (the leakage, bilinear): the contributors are the terms of those sums, split
//! further by each source's noise components (each component's unit quantities are linear
//! in its PSD and add up to its spectrum's: [`super::super::ComponentData`]). So
//!
//! ```text
//! G_total,k(f) = Σ_{s,c} P_s,kk·G_s,c(f)  +  Σ_{s≤s'} L_k,ss'(f)  +  M_k(f) + X_k(f) + B_k(f)
//! ```
//!
//! (direct components, leakage pair terms, motion, initial-rate cross term, initial-rate
//! bias) holds bin by bin to rounding, and the same sum τ by τ for the Allan variances.
//! The bounds are each contributor's alone: they do not add (a Gaussian's variances do, its
//! 95 % bounds in quadrature; the leakage's generalised chi-square does not).

use super::{Gains, Predictor};
use crate::error::Result;
use crate::propagation::bands::SpectralGrid;
use crate::propagation::ComponentData;
use crate::propagation::{
    integrated_psd, p95_bound, position_distribution, Axes, Contribution, ContributionKind,
    Spectra, Stage4,
};

/// `v·gain` element by element.
fn scaled(v: &[f64], gain: f64) -> Vec<f64> {
    v.iter().map(|x| gain * x).collect()
}

/// `a − b` element by element.
fn minus(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

impl Predictor {
    /// The label of source `i` of the design (empty when it is the design's only source).
    fn source_label(&self, g: &Gains, i: usize) -> String {
        let s = &g.sources[i];
        let mut parts = Vec::new();
        if g.used.len() > 1 {
            parts.push(self.models[s.model].name().to_string());
        }
        if self.models[s.model].has_common_mode() {
            parts.push(
                if s.common {
                    "common mode"
                } else {
                    "independent"
                }
                .to_string(),
            );
        }
        parts.join(", ")
    }

    /// The name of component `cd` of source `src` as a direct contributor.
    fn direct_name(&self, g: &Gains, src: &super::Src, cd: &ComponentData) -> String {
        let model = &self.models[src.model];
        let mut name = if g.used.len() > 1 {
            format!("{}: {}", model.name(), cd.name)
        } else {
            cd.name.clone()
        };
        if src.common {
            name += " (common mode)";
        }
        name
    }

    /// Whether the j-th pair of sources has a leakage term on any output, whether it is a
    /// source's own (diagonal) and its name.
    fn leak_name(&self, g: &Gains, j: usize) -> Option<(bool, String)> {
        let live = (0..6).any(|k| g.leak[k].get(j).is_some_and(|t| t.g != 0.0 || t.h != 0.0));
        if !live {
            return None;
        }
        let (ia, ib) = g.pairs[j];
        let (la, lb) = (self.source_label(g, ia), self.source_label(g, ib));
        Some(if ia == ib {
            (
                true,
                if la.is_empty() {
                    "leakage".to_string()
                } else {
                    format!("leakage: {la}")
                },
            )
        } else {
            (false, format!("leakage cross: {la} × {lb}"))
        })
    }

    /// The j-th pair's leakage Allan variances of output k (with the mean drift for the
    /// accelerations, of the integral for `velocity`).
    fn leak_pair_avar(&self, g: &Gains, j: usize, k: usize, velocity: bool) -> Result<Vec<f64>> {
        let mut v = vec![0.0; self.spectra[0].taus.len()];
        if let Some(t) = g.leak[k].get(j) {
            self.add_leak_term_avar(t, velocity, !velocity, &mut v)?;
        }
        Ok(v)
    }

    /// The initial rate error's cross term's Allan variance on linear axis a.
    fn initial_rate_avar(&self, g: &Gains, a: usize) -> Vec<f64> {
        let omega0_var = self.omega0_var();
        let mut v = vec![0.0; self.spectra[0].taus.len()];
        for s in &g.sources {
            let w0 = super::omega0_cross_gain(&g.est.quadratic[a], &s.c, omega0_var) * g.k2;
            if w0 > 0.0 {
                v.iter_mut()
                    .zip(&self.spectra[s.spectrum].unit_int)
                    .for_each(|(x, u)| *x += w0 * u);
            }
        }
        v
    }

    /// The dominant contributor of the linear acceleration's and of the angular velocity's
    /// Allan variance per axis and τ: the largest of the contributions' (as
    /// [`crate::propagation::DesignSummary::of`] reads them from a budget), from the gains and
    /// the motion's Allan variances, without the spectra.
    pub(super) fn dominant(
        &self,
        g: &Gains,
        motion_avar: Option<&[Vec<f64>; 3]>,
    ) -> Result<[Axes<Vec<String>>; 2]> {
        let n_tau = self.spectra[0].taus.len();
        /// A contributor's name, its linear and angular-velocity Allan variances per axis.
        type Part = (String, [Vec<f64>; 3], Option<[Vec<f64>; 3]>);
        let mut parts: Vec<Part> = Vec::new();
        for src in &g.sources {
            for cd in self.spectra[src.spectrum].component_data()? {
                parts.push((
                    self.direct_name(g, src, cd),
                    std::array::from_fn(|a| scaled(&cd.unit_lin, src.p[a][a] * g.k2)),
                    Some(std::array::from_fn(|a| {
                        scaled(&cd.unit_int, src.c[a][a] * g.k2)
                    })),
                ));
            }
        }
        for j in 0..g.pairs.len() {
            let Some((_, name)) = self.leak_name(g, j) else {
                continue;
            };
            let lin = [
                self.leak_pair_avar(g, j, 0, false)?,
                self.leak_pair_avar(g, j, 1, false)?,
                self.leak_pair_avar(g, j, 2, false)?,
            ];
            let vel = [
                self.leak_pair_avar(g, j, 3, true)?,
                self.leak_pair_avar(g, j, 4, true)?,
                self.leak_pair_avar(g, j, 5, true)?,
            ];
            parts.push((name, lin, Some(vel)));
        }
        if let Some(m) = motion_avar {
            parts.push(("motion".into(), m.clone(), None));
        }
        if self.omega0_var() > 0.0 {
            parts.push((
                "initial rate × noise".into(),
                std::array::from_fn(|a| self.initial_rate_avar(g, a)),
                None,
            ));
        }
        let pick = |angular: bool| {
            Axes::from_fn(|a| {
                (0..n_tau)
                    .map(|i| {
                        crate::propagation::largest(parts.iter().filter_map(|(name, lin, vel)| {
                            let v = if angular { vel.as_ref()? } else { lin };
                            Some((name.as_str(), v[a][i]))
                        }))
                    })
                    .collect()
            })
        };
        Ok([pick(false), pick(true)])
    }

    /// The design's contributions (module docs), from its gains, its spectra (for the motion
    /// terms) and its bounds (for the tilt's).
    pub(super) fn contributions(
        &self,
        g: &Gains,
        grid: &SpectralGrid,
        spectra: &Spectra,
        bounds: &Stage4,
    ) -> Result<Vec<Contribution>> {
        let p0 = &self.spectra[0];
        let freq = &p0.freq;
        let nav = &self.settings.navigation;
        let nav_active = nav.is_active();
        // The noise alone: the navigation without the initial errors.
        let noise_nav = crate::navigation::Navigation {
            initial_angular_velocity_error_rad_s: 0.0,
            initial_tilt_error_rad: 0.0,
            ..*nav
        };
        let mut out = Vec::new();
        // The direct terms: each component of each source.
        for src in &g.sources {
            let prepared = &self.spectra[src.spectrum];
            let model = &self.models[src.model];
            for cd in prepared.component_data()? {
                let name = self.direct_name(g, src, cd);
                let mut c = Contribution::new(name, ContributionKind::Direct);
                c.model = Some(model.name().to_string());
                c.common_mode = src.common;
                let lin = |a: usize| src.p[a][a] * g.k2;
                let ang = |a: usize| src.c[a][a] * g.k2;
                let on_grid = |v: &[f64], gain: f64| grid.make(|i| gain * v[i]);
                c.linear_acceleration_psd = Some(Axes::from_fn(|a| on_grid(&cd.gn_window, lin(a))));
                c.angular_acceleration_psd =
                    Some(Axes::from_fn(|a| on_grid(&cd.gn_window, ang(a))));
                c.angular_velocity_psd = Some(Axes::from_fn(|a| {
                    let gain = ang(a);
                    grid.make(|i| integrated_psd(gain * cd.gn[i], freq[i]))
                }));
                c.linear_acceleration_avar = Some(Axes::from_fn(|a| scaled(&cd.unit_lin, lin(a))));
                c.angular_acceleration_avar = Some(Axes::from_fn(|a| scaled(&cd.unit_lin, ang(a))));
                c.angular_velocity_avar = Some(Axes::from_fn(|a| scaled(&cd.unit_int, ang(a))));
                if nav_active {
                    let kernels = cd.nav.as_ref().expect("prepared with navigation");
                    let b = crate::navigation::bounds(
                        &[crate::navigation::SourceGains {
                            kernels,
                            double_integral: &cd.unit_var,
                            p: src.p.map(|r| r.map(|v| v * g.k2)),
                        }],
                        &g.est.quadratic,
                        &noise_nav,
                    );
                    c.position_error_p95_m = Some(b.position.into());
                    c.orientation_error_p95_rad = Some(b.orientation.into());
                } else {
                    c.position_error_p95_m =
                        Some(Axes::from_fn(|a| p95_bound(&cd.unit_var, lin(a))));
                    c.orientation_error_p95_rad =
                        Some(Axes::from_fn(|a| p95_bound(&cd.unit_var, ang(a))));
                }
                out.push(c);
            }
        }
        // The leakage: one term per pair of sources.
        let leak_shape = if nav_active {
            None
        } else {
            self.leakage_shape(g)
        };
        let n_leak_terms = (0..g.pairs.len())
            .filter(|&j| self.leak_name(g, j).is_some())
            .count();
        for (j, &(ia, _)) in g.pairs.iter().enumerate() {
            let Some((diagonal, name)) = self.leak_name(g, j) else {
                continue;
            };
            let mut c = if diagonal {
                let mut c = Contribution::new(name, ContributionKind::Leakage);
                c.model = Some(self.models[g.sources[ia].model].name().to_string());
                c.common_mode = g.sources[ia].common;
                c
            } else {
                Contribution::new(name, ContributionKind::LeakageCross)
            };
            // `0.0 +`: a term's −0.0 is written as 0.0, as the sum from zero always wrote it.
            let at = |k: usize, i: usize| match g.leak[k].get(j) {
                Some(t) => 0.0 + self.leak_term_at(t, i),
                None => 0.0,
            };
            c.linear_acceleration_psd = Some(Axes::from_fn(|k| grid.make(|i| at(k, i))));
            c.angular_acceleration_psd = Some(Axes::from_fn(|a| grid.make(|i| at(3 + a, i))));
            c.angular_velocity_psd = Some(Axes::from_fn(|a| {
                grid.make(|i| integrated_psd(at(3 + a, i), freq[i]))
            }));
            let avar = |k0: usize, velocity: bool| -> Result<Axes<Vec<f64>>> {
                Ok(Axes {
                    x: self.leak_pair_avar(g, j, k0, velocity)?,
                    y: self.leak_pair_avar(g, j, k0 + 1, velocity)?,
                    z: self.leak_pair_avar(g, j, k0 + 2, velocity)?,
                })
            };
            c.linear_acceleration_avar = Some(avar(0, false)?);
            c.angular_acceleration_avar = Some(avar(3, false)?);
            c.angular_velocity_avar = Some(avar(3, true)?);
            // The leakage alone, where the design's leakage is this one term and its
            // distribution is known.
            // Only where the quadratic form's eigenvalues are a pair ±m on every axis (the
            // cube's family: its distribution is a mixture, quick to invert); the general
            // generalised chi-square with no Gaussian part to damp its characteristic function
            // took seconds a budget to integrate.
            let pairs = leak_shape.as_ref().is_some_and(|(_, mu)| {
                mu.iter()
                    .all(|m| matches!(m.as_slice(), [a, b] if (a + b).abs() <= 1e-9 * b.abs()))
            });
            if let (true, 1, true, Some((eig, mu))) = (diagonal, n_leak_terms, pairs, &leak_shape) {
                let zero = vec![0.0; p0.time_s.len()];
                let q = position_distribution::bounds(&eig[1], [&zero, &zero, &zero], mu);
                c.position_error_p95_m = Some(q.p95.into());
            }
            out.push(c);
        }
        // The motion, the initial rate error's cross term and its bias: the motion spectrum
        // without the initial error, with it, and with its bias (their differences).
        let omega0_var = self.omega0_var();
        if let Some(total) = &spectra.motion {
            let n_tau = p0.taus.len();
            let plain = self.motion_psd(g, 0.0, false)?;
            if let Some(m) = &plain {
                let mut c = Contribution::new("motion", ContributionKind::Motion);
                c.linear_acceleration_psd = Some(Axes::from_fn(|a| grid.make(|i| m[a][i])));
                let avar = self
                    .motion_avar(g, Some(m))?
                    .expect("a motion spectrum has Allan variances");
                c.linear_acceleration_avar = Some(avar.into());
                out.push(c);
            }
            if omega0_var > 0.0 {
                let with_error = self
                    .motion_psd(g, omega0_var, false)?
                    .expect("an initial error has a motion spectrum");
                let mut c =
                    Contribution::new("initial rate × noise", ContributionKind::InitialRateCross);
                c.linear_acceleration_psd = Some(Axes::from_fn(|a| {
                    grid.make(|i| with_error[a][i] - plain.as_ref().map_or(0.0, |m| m[a][i]))
                }));
                // The total's motion spectrum is on the grid already: the error's with it.
                let with_error: [Vec<f64>; 3] = with_error.map(|v| grid.of_bins(v));
                c.linear_acceleration_avar = Some(Axes::from_fn(|a| self.initial_rate_avar(g, a)));
                out.push(c);
                let mut c = Contribution::new("initial errors", ContributionKind::InitialErrors);
                c.linear_acceleration_psd =
                    Some(Axes::from_fn(|a| minus(&total[a], &with_error[a])));
                // A constant bias has no Allan variance.
                c.linear_acceleration_avar = Some(Axes::from_fn(|_| vec![0.0; n_tau]));
                out.push(c);
            }
        }
        // The initial errors in the navigation bounds.
        let initial =
            nav.initial_angular_velocity_error_rad_s > 0.0 || nav.initial_tilt_error_rad > 0.0;
        if initial {
            let zero_p = [[0.0; 6]; 6];
            let b = crate::navigation::bounds(
                &[crate::navigation::SourceGains {
                    kernels: p0.nav.as_ref().expect("prepared with navigation"),
                    double_integral: &p0.unit_var,
                    p: zero_p,
                }],
                &g.est.quadratic,
                nav,
            );
            let c = match out
                .iter_mut()
                .find(|c| c.kind == ContributionKind::InitialErrors)
            {
                Some(c) => c,
                None => {
                    out.push(Contribution::new(
                        "initial errors",
                        ContributionKind::InitialErrors,
                    ));
                    out.last_mut().expect("just pushed")
                }
            };
            c.position_error_p95_m = Some(b.position.into());
            c.orientation_error_p95_rad = Some(b.orientation.into());
        }
        if let Some(t) = &bounds.tilt95 {
            // x, y: the tilt's linear path θ × g; z: the vertical's second-order tilt term
            // alone (its bounds without the linear analysis' vertical errors).
            // (Computed in stage 4 from the total's eigenvalues.)
            let mut tilt = t.clone();
            tilt.z = bounds
                .tilt_alone_z95
                .clone()
                .unwrap_or_else(|| vec![0.0; p0.time_s.len()]);
            let mut c = Contribution::new("gravity tilt", ContributionKind::GravityTilt);
            c.position_error_p95_m = Some(tilt);
            out.push(c);
        }
        Ok(out)
    }
}
