//! `Expr::eval` runs inside the integrator's right-hand side and must not
//! allocate. A counting global allocator proves it.

use ferrovia_alloc_count::{Counting, allocations};
use ferrovia_expr::{Expr, Symbol, UserFn, parse};

#[global_allocator]
static GLOBAL: Counting = Counting;

fn user(id: usize, order: u8, a: &[f64]) -> f64 {
    match (id, order) {
        (0, 0) => a[0].sin(),
        (0, 1) => a[0].cos(),
        (0, 2) => -a[0].sin(),
        (1, _) => a[0] * a[1],
        _ => f64::NAN,
    }
}

#[test]
fn eval_does_not_allocate() {
    let src = "sin(x)*cos(y) + tan(x/3) + asin(x/9) + acos(y/9) + atan(x) + atan2(y, x) \
               + sinh(x) + cosh(y) + tanh(x) + exp(-y) + ln(2 + x) + log10(3 + y) \
               + sqrt(abs(x*y)) + sign(x) + step(y) + min(x, y, t) + max(x, 1) \
               + hypot(x, y) + clamp(t, -1, 1) + x^y^2 + zeta(x - L) * mu(y, t) - pi";
    let ast = parse(src).unwrap();
    let e = Expr::compile(
        &ast,
        &|n| match n {
            "x" => Some(Symbol::Var(0)),
            "y" => Some(Symbol::Var(1)),
            "t" => Some(Symbol::Var(2)),
            "L" => Some(Symbol::Const(2.0)),
            _ => None,
        },
        &|n| match n {
            "zeta" => Some(UserFn {
                id: 0,
                max_order: 2,
                arity: 1,
            }),
            "mu" => Some(UserFn {
                id: 1,
                max_order: 0,
                arity: 2,
            }),
            _ => None,
        },
    )
    .unwrap();
    // Derivatives add select nodes and higher-order user calls.
    let dx = e.derivative(0).unwrap();
    let dxx = dx.derivative(0).unwrap();
    let exprs = [e, dx, dxx];
    let mut bufs: Vec<Vec<f64>> = exprs.iter().map(|e| vec![0.0; e.node_count()]).collect();

    let mut sum = 0.0;
    let n = allocations(|| {
        for i in 0..2000 {
            let q = [
                0.5 + (i as f64) * 1e-3,
                0.7 - (i as f64) * 1e-3,
                (i as f64) * 1e-3 - 1.0,
            ];
            for (e, buf) in exprs.iter().zip(bufs.iter_mut()) {
                sum += e.eval(&q, &user);
                sum += e.eval_with_buffer(&q, &user, buf);
            }
        }
    });
    assert!(sum.is_finite(), "{sum}");
    assert_eq!(n, 0, "eval allocated {n} times");

    // The counter does see allocations.
    let n = allocations(|| {
        std::hint::black_box(vec![1u8; 10]);
    });
    assert_eq!(n, 1);
}
