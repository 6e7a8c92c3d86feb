//! Bracketed root finding: regula falsi in its Illinois variant, which keeps
//! the bracket of bisection and converges superlinearly on smooth functions.

/// A root of `f` between `a` and `b`, where `fa = f(a)` and `fb = f(b)` have
/// opposite signs. The search ends at the first estimate `t` for which
/// `close(t, f(t), a, b)` holds (with the current bracket `a`, `b`), or after
/// `max_iter` estimates with the end of the bracket on `fb`'s side. Errors of
/// `f` are passed on.
pub fn illinois<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    close: impl Fn(f64, f64, f64, f64) -> bool,
    max_iter: usize,
) -> Result<f64, E> {
    // Which end moved last: halving the other end's value when the same end
    // moves twice is what stops regula falsi from stalling.
    let mut last = 0i8;
    for _ in 0..max_iter {
        let t = (a * fb - b * fa) / (fb - fa);
        let t = if (t - a) * (t - b) < 0.0 {
            t
        } else {
            0.5 * (a + b)
        };
        let ft = f(t)?;
        if ft == 0.0 || close(t, ft, a, b) {
            return Ok(t);
        }
        if (ft > 0.0) == (fb > 0.0) {
            b = t;
            fb = ft;
            if last == -1 {
                fa *= 0.5;
            }
            last = -1;
        } else {
            a = t;
            fa = ft;
            if last == 1 {
                fb *= 0.5;
            }
            last = 1;
        }
    }
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::convert::Infallible;

    #[test]
    fn finds_roots_of_smooth_and_kinked_functions() {
        let ok = |x: f64| -> Result<f64, Infallible> { Ok(x) };
        let cubic = |x: f64| ok(x * x * x - 2.0);
        let r = illinois(
            cubic,
            (0.0, -2.0),
            (2.0, 6.0),
            |_, _, a, b| (b - a).abs() < 1e-14,
            200,
        );
        assert!((r.unwrap() - 2f64.cbrt()).abs() < 1e-13);
        // Bracket given high end first, and a kink at the root.
        let kink = |x: f64| ok(if x > 0.3 { 5.0 * (x - 0.3) } else { x - 0.3 });
        let r = illinois(
            kink,
            (1.0, 3.5),
            (0.0, -0.3),
            |_, fx, _, _| fx.abs() < 1e-15,
            200,
        );
        assert!((r.unwrap() - 0.3).abs() < 1e-14);
    }

    #[test]
    fn errors_of_the_function_are_passed_on() {
        let f = |x: f64| if x > 0.5 { Err("too far") } else { Ok(x - 0.9) };
        assert_eq!(
            illinois(f, (0.0, -0.9), (1.0, 0.1), |_, _, _, _| false, 50),
            Err("too far")
        );
    }
}
