//! Many expressions evaluated together as one flat instruction list.
//!
//! The equations-of-motion builder evaluates dozens of small expressions per
//! call (every body's map, its Jacobian entries, its convective terms). One
//! [`Tape`] merges them into a single hash-consed arena, so a subexpression
//! shared by several of them (`(z1 - z2)/L`, `zeta'(x - L)`) is computed
//! once; constants are written into the buffer once, when it is made; and the
//! derivatives of one user function at one argument (`zeta`, `zeta'`,
//! `zeta''` at `x`) are asked for in one call, so a harmonic profile costs one
//! `sin_cos` instead of three trigonometric calls.

use std::collections::HashMap;

use crate::builtins::{Fn1, Fn2};
use crate::expr::{Builder, Id, Node};
use crate::{Expr, Scalar};

/// The user functions a [`Tape`] calls (the same contract as the `user`
/// callback of [`Expr::eval`]).
pub trait UserFunctions {
    /// Derivative `order` of user function `id` at `args`.
    fn call(&self, id: usize, order: u8, args: &[f64]) -> f64;

    /// Derivatives 0, 1, .., `out.len() - 1` of the one-argument function
    /// `id` at `arg`. The default calls [`UserFunctions::call`] per order;
    /// implement it when the orders share work (a harmonic's `sin_cos`).
    fn call_orders(&self, id: usize, arg: f64, out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.call(id, k as u8, &[arg]);
        }
    }
}

/// The user functions of a [`Tape`] evaluated over a [`Scalar`]: every
/// [`UserFunctions`] serves `f64`; a tracing implementation serves
/// [`crate::Sym`] (a harmonic profile recorded as its formula, a table as an
/// opaque call).
pub trait UserCalls<S> {
    /// Derivative `order` of user function `id` at `args`.
    fn call(&self, id: usize, order: u8, args: &[S]) -> S;
    /// Derivatives 0, 1, .., `out.len() - 1` of one-argument function `id` at `arg`.
    fn call_orders(&self, id: usize, arg: S, out: &mut [S]);
}

impl<U: UserFunctions + ?Sized> UserCalls<f64> for U {
    #[inline]
    fn call(&self, id: usize, order: u8, args: &[f64]) -> f64 {
        UserFunctions::call(self, id, order, args)
    }
    #[inline]
    fn call_orders(&self, id: usize, arg: f64, out: &mut [f64]) {
        UserFunctions::call_orders(self, id, arg, out)
    }
}

/// 16 bytes (ids and slots are u32): with its output slot an instruction
/// is 20 bytes, so a large model's tapes stream less memory per evaluation.
#[derive(Clone, Copy, Debug)]
enum Op {
    Var(u32),
    Neg(u32),
    Add(u32, u32),
    Sub(u32, u32),
    Mul(u32, u32),
    Div(u32, u32),
    Pow(u32, u32),
    F1(Fn1, u32),
    F2(Fn2, u32, u32),
    Select(u32, u32, u32),
    /// A two-argument user function (one order).
    User2 {
        id: u32,
        order: u8,
        args: [u32; 2],
    },
    /// Orders 0 ..= count - 1 of a one-argument user function at `arg`,
    /// into `count` consecutive slots.
    Orders {
        id: u32,
        arg: u32,
        count: u8,
    },
}

/// Several expressions compiled into one instruction list over one buffer.
///
/// ```
/// use ferrovia_expr::{parse, Expr, Symbol, Tape, UserFunctions};
///
/// let compile = |src: &str| {
///     let vars = |n: &str| match n {
///         "x" => Some(Symbol::Var(0)),
///         "y" => Some(Symbol::Var(1)),
///         _ => None,
///     };
///     Expr::compile(&parse(src).unwrap(), &vars, &|_| None).unwrap()
/// };
/// struct NoUser;
/// impl UserFunctions for NoUser {
///     fn call(&self, _: usize, _: u8, _: &[f64]) -> f64 { f64::NAN }
/// }
/// let a = compile("(x - y)/2 + 1");
/// let b = compile("3*((x - y)/2)");
/// let tape = Tape::new(&[&a, &b]);
/// let mut buf = tape.buffer();
/// tape.eval(&[5.0, 1.0], &NoUser, &mut buf);
/// assert_eq!(buf[tape.root(0)], 3.0);
/// assert_eq!(buf[tape.root(1)], 6.0);
/// ```
#[derive(Clone, Debug)]
pub struct Tape {
    /// (output slot, operation), in evaluation order.
    ops: Vec<(u32, Op)>,
    /// Constant slots and their values, written once by [`Tape::buffer`].
    consts: Vec<(u32, f64)>,
    /// Slot of each expression's value, in the order given to [`Tape::new`].
    roots: Vec<usize>,
    len: usize,
}

impl Tape {
    /// Merges `exprs` (shared subexpressions once) into one tape.
    pub fn new(exprs: &[&Expr]) -> Tape {
        let mut b = Builder::new();
        let ids: Vec<Id> = exprs.iter().map(|e| b.import(e)).collect();
        Tape::from_arena(&b.into_nodes(), &ids)
    }

    /// The tape of the nodes `ids` of an arena in topological order.
    pub(crate) fn from_arena(nodes: &[Node], ids: &[Id]) -> Tape {
        // Highest order asked of each one-argument user function per argument.
        let mut orders: HashMap<(usize, Id), u8> = HashMap::new();
        for n in nodes {
            if let Node::User {
                id,
                order,
                arity: 1,
                args,
                ..
            } = *n
            {
                let o = orders.entry((id, args[0])).or_insert(0);
                *o = (*o).max(order);
            }
        }
        let mut slot = vec![0u32; nodes.len()];
        let mut group: HashMap<(usize, Id), u32> = HashMap::new();
        let mut ops = Vec::new();
        let mut consts = Vec::new();
        let mut len = 0u32;
        let mut fresh = |k: u32| {
            let s = len;
            len += k;
            s
        };
        for (i, n) in nodes.iter().enumerate() {
            let s = |c: Id| slot[c as usize];
            let op = match *n {
                Node::Const(v) => {
                    let out = fresh(1);
                    consts.push((out, v));
                    slot[i] = out;
                    continue;
                }
                Node::User {
                    id,
                    order,
                    arity: 1,
                    args,
                    ..
                } => {
                    let key = (id, args[0]);
                    let base = match group.get(&key) {
                        Some(&base) => base,
                        None => {
                            let count = orders[&key] + 1;
                            let base = fresh(u32::from(count));
                            ops.push((
                                base,
                                Op::Orders {
                                    id: id as u32,
                                    arg: s(args[0]),
                                    count,
                                },
                            ));
                            group.insert(key, base);
                            base
                        }
                    };
                    slot[i] = base + u32::from(order);
                    continue;
                }
                Node::User {
                    id, order, args, ..
                } => Op::User2 {
                    id: id as u32,
                    order,
                    args: [s(args[0]), s(args[1])],
                },
                Node::Var(v) => Op::Var(v as u32),
                Node::Neg(a) => Op::Neg(s(a)),
                Node::Add(a, c) => Op::Add(s(a), s(c)),
                Node::Sub(a, c) => Op::Sub(s(a), s(c)),
                Node::Mul(a, c) => Op::Mul(s(a), s(c)),
                Node::Div(a, c) => Op::Div(s(a), s(c)),
                Node::Pow(a, c) => Op::Pow(s(a), s(c)),
                Node::F1(f, a) => Op::F1(f, s(a)),
                Node::F2(f, a, c) => Op::F2(f, s(a), s(c)),
                Node::Select(c, p, m) => Op::Select(s(c), s(p), s(m)),
            };
            let out = fresh(1);
            slot[i] = out;
            ops.push((out, op));
        }
        Tape {
            ops,
            consts,
            roots: ids.iter().map(|&i| slot[i as usize] as usize).collect(),
            len: len as usize,
        }
    }

    /// A buffer for [`Tape::eval`] with the constants already in place.
    pub fn buffer<S: Scalar>(&self) -> Vec<S> {
        let mut buf = vec![S::c(0.0); self.len];
        self.init(&mut buf);
        buf
    }

    /// Length of the buffer [`Tape::eval`] needs.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the tape has no slots (it was made from no expressions).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Writes the constants into `buf` (at least [`Tape::len`] long), for a
    /// buffer that is not made by [`Tape::buffer`], e.g. a stack array.
    pub fn init<S: Scalar>(&self, buf: &mut [S]) {
        for &(s, v) in &self.consts {
            buf[s as usize] = S::c(v);
        }
    }

    /// Slot in the buffer of the value of expression `i` of [`Tape::new`].
    pub fn root(&self, i: usize) -> usize {
        self.roots[i]
    }

    /// Number of instructions evaluated per call (constants excluded).
    pub fn ops(&self) -> usize {
        self.ops.len()
    }

    /// Evaluates every expression into `buf` (made by [`Tape::buffer`] or
    /// prepared by [`Tape::init`]);
    /// read values with [`Tape::root`]. Does not allocate. Both branches of
    /// piecewise functions are evaluated, as in [`Expr::eval_with_buffer`].
    /// Generic over the [`Scalar`]: with [`crate::Sym`] it records the tape
    /// into the active trace instead.
    ///
    /// # Panics
    /// If `buf` is shorter than [`Tape::len`] or a slot is out of range of `vars`.
    pub fn eval<S: Scalar, U: UserCalls<S> + ?Sized>(&self, vars: &[S], user: &U, buf: &mut [S]) {
        let buf = &mut buf[..self.len];
        for &(out, op) in &self.ops {
            let v = |c: u32| buf[c as usize];
            let r = match op {
                Op::Var(s) => vars[s as usize],
                Op::Neg(a) => -v(a),
                Op::Add(a, b) => v(a) + v(b),
                Op::Sub(a, b) => v(a) - v(b),
                Op::Mul(a, b) => v(a) * v(b),
                Op::Div(a, b) => v(a) / v(b),
                Op::Pow(a, b) => v(a).powf(v(b)),
                Op::F1(f, a) => f.apply(v(a)),
                Op::F2(f, a, b) => f.apply(v(a), v(b)),
                Op::Select(c, p, n) => S::select(v(c), || v(p), || v(n)),
                Op::User2 { id, order, args } => {
                    user.call(id as usize, order, &[v(args[0]), v(args[1])])
                }
                Op::Orders { id, arg, count } => {
                    let x = v(arg);
                    let o = out as usize;
                    user.call_orders(id as usize, x, &mut buf[o..o + usize::from(count)]);
                    continue;
                }
            };
            buf[out as usize] = r;
        }
    }
}

#[cfg(test)]
mod tests {
    /// The instruction layout the memory budget of large models counts on.
    #[test]
    fn an_instruction_is_20_bytes() {
        assert_eq!(std::mem::size_of::<super::Op>(), 16);
        assert_eq!(std::mem::size_of::<(u32, super::Op)>(), 20);
    }
}
