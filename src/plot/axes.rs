//! Axis ranges, tick labels and line clipping.

use super::*;

use crate::error::{Error, Result};

/// `m/s^2` → `m/s²`, `rad/s^2` → `rad/s²`.
pub(super) fn pretty_unit(u: &str) -> String {
    u.replace("^2", "²").replace("^3", "³")
}

pub(super) fn superscript(k: i64) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::from("10");
    if k < 0 {
        s.push('⁻');
    }
    for c in k.unsigned_abs().to_string().chars() {
        s.push(SUP[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// Tick text for a linear axis spanning `span`.
pub(super) fn linear_label(v: f64, lo: f64, hi: f64) -> String {
    let big = lo.abs().max(hi.abs());
    if v.abs() <= 1e-9 * (hi - lo) {
        return "0".into();
    }
    if !(1e-3..1e5).contains(&big) {
        return format!("{v:.1e}");
    }
    let step = (hi - lo) / 8.0;
    let decimals = (-step.log10().floor()).clamp(0.0, 6.0) as usize;
    format!("{v:.decimals$}")
}

/// The axis range, in mapped coordinates, for a scale and the mapped data extent.
pub(super) fn axis_range(
    scale: Scale,
    data: Option<(f64, f64)>,
    fixed: Option<(f64, f64)>,
) -> Result<(f64, f64)> {
    if let Some((a, b)) = fixed {
        let (ma, mb) = (scale.map(a), scale.map(b));
        return match (ma, mb) {
            (Some(a), Some(b)) if b > a => Ok((a, b)),
            _ => Err(Error::invalid(
                "range",
                format!("axis range [{a}, {b}] is empty or not valid on this scale"),
            )),
        };
    }
    let (lo, hi) = data.ok_or_else(|| Error::Plot("nothing to plot: no finite data".into()))?;
    let range = match scale {
        Scale::Log => {
            let (mut a, mut b) = ((lo + 1e-9).floor(), (hi - 1e-9).ceil());
            if b <= a {
                a -= 0.5;
                b += 0.5;
                a = a.floor();
                b = b.ceil();
            }
            (a, b)
        }
        Scale::Linear => {
            if hi > lo {
                let pad = 0.05 * (hi - lo);
                (lo - pad, hi + pad)
            } else {
                let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
                (lo - d, hi + d)
            }
        }
    };
    // Data near ±f64::MAX make the padded span overflow: no axis can show it.
    let span = range.1 - range.0;
    if !(span.is_finite() && span > 0.0) {
        return Err(Error::Plot(format!(
            "the data span [{lo:e}, {hi:e}] is too wide for a linear axis"
        )));
    }
    Ok(range)
}

pub(super) fn extend(r: &mut Option<(f64, f64)>, v: f64) {
    *r = Some(match *r {
        None => (v, v),
        Some((a, b)) => (a.min(v), b.max(v)),
    });
}

/// The part of the segment `a → b` inside the box (Liang–Barsky): its ends, and whether they
/// are `a` and `b` themselves (unclipped).
pub(super) fn clip_segment(
    a: Point,
    b: Point,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<(Point, Point, bool, bool)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| (a.0 + t * dx, a.1 + t * dy);
    Some((at(t0), at(t1), t0 <= 0.0, t1 >= 1.0))
}

#[cfg(test)]
mod tests {
    use super::{axis_range, clip_segment, Scale};

    #[test]
    fn an_overflowing_span_is_an_error_not_an_endless_axis() {
        let e = axis_range(Scale::Linear, Some((-1e308, 1e308)), None).unwrap_err();
        assert!(e.to_string().contains("too wide"), "{e}");
        assert!(axis_range(Scale::Linear, Some((-1e300, 1e300)), None).is_ok());
        assert!(axis_range(Scale::Linear, Some((f64::MAX, f64::MAX)), None).is_err());
    }

    #[test]
    fn segments_are_clipped_to_the_box_exactly() {
        let b = ((0.0, 1.0), (0.0, 1.0));
        // Inside: unchanged, both ends kept.
        assert_eq!(
            clip_segment((0.2, 0.2), (0.8, 0.6), b.0, b.1),
            Some(((0.2, 0.2), (0.8, 0.6), true, true))
        );
        // Leaving through the right edge at x = 1, y = 0.5 (exact in binary).
        assert_eq!(
            clip_segment((0.5, 0.5), (1.5, 0.5), b.0, b.1),
            Some(((0.5, 0.5), (1.0, 0.5), true, false))
        );
        // Entering through the bottom and leaving through the top: y = 2x − 0.5.
        assert_eq!(
            clip_segment((0.25, 0.0 - 0.0), (0.75, 1.0), b.0, b.1),
            Some(((0.25, 0.0), (0.75, 1.0), true, true))
        );
        let (c, d, s, e) = clip_segment((0.0, -1.0), (1.0, 3.0), b.0, b.1).unwrap();
        assert_eq!((c, d, s, e), ((0.25, 0.0), (0.5, 1.0), false, false));
        // Entirely outside, or parallel outside an edge.
        assert_eq!(clip_segment((1.5, 0.0), (2.0, 1.0), b.0, b.1), None);
        assert_eq!(clip_segment((0.0, 1.5), (1.0, 1.5), b.0, b.1), None);
        assert_eq!(clip_segment((-1.0, 0.9), (0.9, 3.0), b.0, b.1), None);
    }
}
