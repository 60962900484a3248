//! Brent's derivative-free minimiser on a bracket (Brent 1973, ch. 5): golden
//! sections safeguarding parabolic steps. One implementation serves the loop
//! analysis's searches on the frequency axis and the portrait's refinement of
//! minima between grid points; each says where to start and how fine to go.

/// (3 − √5)/2, the golden-section fraction.
pub const GOLD: f64 = 0.381_966_011_250_105_1;

/// Where the search starts.
#[derive(Debug, Clone, Copy)]
pub enum Start {
    /// From this interior point (its value is computed first).
    At(f64),
    /// From the interior point `x` whose value `fx` the caller has already.
    Known { x: f64, fx: f64 },
    /// From the bracket's midpoint, with f there and at both ends known
    /// (`mid`, `lo`, `hi`): as if the previous steps had spanned the whole
    /// bracket, so a parabolic step is allowed at once.
    Parabola { mid: f64, lo: f64, hi: f64 },
}

/// The minimum of `f` on [lo, hi]: (x, f(x)).
///
/// `tol(x)` is the abscissa tolerance near x (the search stops when x is
/// within twice it of the bracket's centre and the bracket is that narrow);
/// at most `max_steps` new evaluations. `f` gets `p` for its own state and may
/// fail; the first error ends the search.
pub fn minimize<P, E>(
    p: &mut P,
    mut f: impl FnMut(&mut P, f64) -> Result<f64, E>,
    lo: f64,
    hi: f64,
    start: Start,
    tol: impl Fn(f64) -> f64,
    max_steps: usize,
) -> Result<(f64, f64), E> {
    let (mut a, mut b) = (lo, hi);
    let (mut x, mut w, mut v, mut fx, mut fw, mut fv, mut e);
    match start {
        Start::Parabola { mid, lo: fl, hi: fh } => {
            (x, w, v, fx, fw, fv, e) = (0.5 * (lo + hi), lo, hi, mid, fl, fh, hi - lo);
        }
        Start::At(x0) => {
            x = x0;
            fx = f(p, x)?;
            (w, v, fw, fv, e) = (x, x, fx, fx, 0.0);
        }
        Start::Known { x: x0, fx: f0 } => {
            (x, w, v, fx, fw, fv, e) = (x0, x0, x0, f0, f0, f0, 0.0);
        }
    }
    let mut d = 0.0_f64;
    for _ in 0..max_steps {
        let xm = 0.5 * (a + b);
        let tol1 = tol(x);
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            // Parabola through x, w, v.
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut pp = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                pp = -pp;
            }
            q = q.abs();
            if pp.abs() < (0.5 * q * e).abs() && pp > q * (a - x) && pp < q * (b - x) {
                e = d;
                d = pp / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(xm - x);
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= xm { a - x } else { b - x };
            d = GOLD * e;
        }
        let u = x + if d.abs() >= tol1 { d } else { tol1.copysign(d) };
        let fu = f(p, u)?;
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    Ok((x, fx))
}
