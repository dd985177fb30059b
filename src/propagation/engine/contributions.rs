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

use super::{Gains, Predictor, TermOf};
use crate::error::Result;
use crate::propagation::{
    earth_vertical, integrated_psd, p95_bound, position_distribution, Axes, Contribution,
    ContributionKind, IntegralBounds, Spectra, Stage4,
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

    /// The design's contributions (module docs), from its gains, its spectra (for the motion
    /// terms) and its bounds (for the tilt's).
    pub(super) fn contributions(
        &self,
        g: &Gains,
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
        let several = g.used.len() > 1;
        let mut out = Vec::new();
        // The direct terms: each component of each source.
        for src in &g.sources {
            let prepared = &self.spectra[src.spectrum];
            let model = &self.models[src.model];
            for cd in prepared.component_data()? {
                let mut name = if several {
                    format!("{}: {}", model.name(), cd.name)
                } else {
                    cd.name.clone()
                };
                if src.common {
                    name += " (common mode)";
                }
                let mut c = Contribution::new(name, ContributionKind::Direct);
                c.model = Some(model.name().to_string());
                c.common_mode = src.common;
                let lin = |a: usize| src.p[a][a] * g.k2;
                let ang = |a: usize| src.c[a][a] * g.k2;
                c.linear_acceleration_psd = Some(Axes::from_fn(|a| scaled(&cd.gn_window, lin(a))));
                c.angular_acceleration_psd = Some(Axes::from_fn(|a| scaled(&cd.gn_window, ang(a))));
                c.angular_velocity_psd = Some(Axes::from_fn(|a| {
                    integrated_psd(&scaled(&cd.gn, ang(a)), freq)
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
                    let [px, py, pz] = b.position;
                    let [ox, oy, oz] = b.orientation;
                    c.position_error_p95_m = Some(Axes {
                        x: px,
                        y: py,
                        z: pz,
                    });
                    c.orientation_error_p95_rad = Some(Axes {
                        x: ox,
                        y: oy,
                        z: oz,
                    });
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
        let n_leak_terms = g
            .pairs
            .iter()
            .enumerate()
            .filter(|&(j, _)| {
                (0..6).any(|k| g.leak[k].get(j).is_some_and(|t| t.g != 0.0 || t.h != 0.0))
            })
            .count();
        for (j, &(ia, ib)) in g.pairs.iter().enumerate() {
            let live = (0..6).any(|k| g.leak[k].get(j).is_some_and(|t| t.g != 0.0 || t.h != 0.0));
            if !live {
                continue;
            }
            let (la, lb) = (self.source_label(g, ia), self.source_label(g, ib));
            let diagonal = matches!(
                g.leak[(0..6).find(|&k| !g.leak[k].is_empty()).unwrap_or(0)][j].of,
                TermOf::Diagonal(_)
            );
            let mut c = if diagonal {
                let name = if la.is_empty() {
                    "leakage".to_string()
                } else {
                    format!("leakage: {la}")
                };
                let mut c = Contribution::new(name, ContributionKind::Leakage);
                c.model = Some(self.models[g.sources[ia].model].name().to_string());
                c.common_mode = g.sources[ia].common;
                c
            } else {
                Contribution::new(
                    format!("leakage cross: {la} × {lb}"),
                    ContributionKind::LeakageCross,
                )
            };
            let psd = |k: usize| {
                let mut v = vec![0.0; freq.len()];
                if let Some(t) = g.leak[k].get(j) {
                    self.add_leak_term_psd(t, &mut v);
                }
                v
            };
            let n_tau = p0.taus.len();
            let avar = |k: usize, velocity: bool, mean: bool| -> Result<Vec<f64>> {
                let mut v = vec![0.0; n_tau];
                if let Some(t) = g.leak[k].get(j) {
                    self.add_leak_term_avar(t, velocity, mean, &mut v)?;
                }
                Ok(v)
            };
            c.linear_acceleration_psd = Some(Axes::from_fn(psd));
            let angular = Axes::from_fn(|a| psd(3 + a));
            c.angular_velocity_psd = Some(Axes::from_fn(|a| integrated_psd(angular.get(a), freq)));
            c.angular_acceleration_psd = Some(angular);
            let [lx, ly, lz] = [
                avar(0, false, true)?,
                avar(1, false, true)?,
                avar(2, false, true)?,
            ];
            c.linear_acceleration_avar = Some(Axes {
                x: lx,
                y: ly,
                z: lz,
            });
            let [ax, ay, az] = [
                avar(3, false, true)?,
                avar(4, false, true)?,
                avar(5, false, true)?,
            ];
            c.angular_acceleration_avar = Some(Axes {
                x: ax,
                y: ay,
                z: az,
            });
            let [vx, vy, vz] = [
                avar(3, true, false)?,
                avar(4, true, false)?,
                avar(5, true, false)?,
            ];
            c.angular_velocity_avar = Some(Axes {
                x: vx,
                y: vy,
                z: vz,
            });
            // The leakage alone, where the design's leakage is this one term and its
            // distribution is known.
            if let (true, 1, Some((eig, mu))) = (diagonal, n_leak_terms, &leak_shape) {
                let zero = vec![0.0; p0.time_s.len()];
                let q = position_distribution::bounds(&eig[1], [&zero, &zero, &zero], mu);
                let [x, y, z] = q.p95;
                c.position_error_p95_m = Some(Axes { x, y, z });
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
                c.linear_acceleration_psd = Some(Axes::from_fn(|a| m[a].clone()));
                let avar = self
                    .motion_avar(g, Some(m))?
                    .expect("a motion spectrum has Allan variances");
                let [x, y, z] = avar;
                c.linear_acceleration_avar = Some(Axes { x, y, z });
                out.push(c);
            }
            if omega0_var > 0.0 {
                let with_error = self
                    .motion_psd(g, omega0_var, false)?
                    .expect("an initial error has a motion spectrum");
                let zero = vec![0.0; freq.len()];
                let mut c =
                    Contribution::new("initial rate × noise", ContributionKind::InitialRateCross);
                c.linear_acceleration_psd = Some(Axes::from_fn(|a| {
                    minus(&with_error[a], plain.as_ref().map_or(&zero, |m| &m[a]))
                }));
                c.linear_acceleration_avar = Some(Axes::from_fn(|a| {
                    let mut v = vec![0.0; n_tau];
                    for s in &g.sources {
                        let w0 =
                            super::omega0_cross_gain(&g.est.quadratic[a], &s.c, omega0_var) * g.k2;
                        if w0 > 0.0 {
                            v.iter_mut()
                                .zip(&self.spectra[s.spectrum].unit_int)
                                .for_each(|(x, u)| *x += w0 * u);
                        }
                    }
                    v
                }));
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
            let [px, py, pz] = b.position;
            let [ox, oy, oz] = b.orientation;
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
            c.position_error_p95_m = Some(Axes {
                x: px,
                y: py,
                z: pz,
            });
            c.orientation_error_p95_rad = Some(Axes {
                x: ox,
                y: oy,
                z: oz,
            });
        }
        if let Some(t) = &bounds.tilt95 {
            // x, y: the tilt's linear path θ × g; z: the vertical's second-order tilt term
            // alone (its bounds without the linear analysis' vertical errors).
            let mut tilt = t.clone();
            let n = p0.time_s.len();
            let mut alone = IntegralBounds::gaussian(Axes::from_fn(|_| vec![0.0; n]));
            earth_vertical(
                &mut alone,
                nav,
                self.settings.record.sample_rate_hz(),
                &p0.time_s,
                &self.tilt_sources(g),
                &bounds.ori95,
            );
            tilt.z = alone.p95.z;
            let mut c = Contribution::new("gravity tilt", ContributionKind::GravityTilt);
            c.position_error_p95_m = Some(tilt);
            out.push(c);
        }
        Ok(out)
    }
}
