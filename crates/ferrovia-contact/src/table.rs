//! Contact tables over the lateral displacement, with the contact point's
//! jumps located, and their O(1) lookup.

use crate::contact::{ContactPoint, Side, Solution, Wheelset};
use crate::error::ContactError;

/// A uniform grid `from:step:to` (m).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Grid {
    pub from: f64,
    pub step: f64,
    pub to: f64,
}

impl Grid {
    /// Checks and counts the nodes (from, from + step, ..., to).
    pub fn nodes(&self) -> Result<Vec<f64>, ContactError> {
        if !(self.from.is_finite() && self.to.is_finite() && self.step.is_finite()) {
            return Err(ContactError::Range(
                "the range has a non-finite bound".into(),
            ));
        }
        if !(self.step > 0.0 && self.to >= self.from) {
            return Err(ContactError::Range(format!(
                "range {}:{}:{} needs FROM <= TO and STEP > 0",
                self.from, self.step, self.to
            )));
        }
        let n = ((self.to - self.from) / self.step + 1e-9).floor() as usize;
        if n > 1_000_000 {
            return Err(ContactError::Range(format!(
                "range has {n} steps, more than 10^6"
            )));
        }
        if ((self.from + n as f64 * self.step) - self.to).abs() > 1e-9 * self.step.max(1e-12) * 1e3
        {
            return Err(ContactError::Range(format!(
                "STEP {} does not divide TO - FROM = {}",
                self.step,
                self.to - self.from
            )));
        }
        Ok((0..=n).map(|k| self.from + k as f64 * self.step).collect())
    }
}

/// A jump of one wheel's contact point between two y: the point where two
/// minima of the gap are equal (two-point contact), located by bisection.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Jump {
    pub side: Side,
    /// Where it jumps (m), within `width` of the true position.
    pub y: f64,
    pub width: f64,
    /// The touching point just before (smaller y) and just after.
    pub before: ContactPoint,
    pub after: ContactPoint,
}

/// The table: the rigid contact at every y of a grid, at one yaw.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ContactTable {
    pub grid: Grid,
    pub yaw: f64,
    /// The roll when it was given, not solved for.
    pub fixed_roll: Option<f64>,
    pub solutions: Vec<Solution>,
    pub jumps: Vec<Jump>,
    /// Half the lateral distance between the touching points at y = 0 (or
    /// the grid node nearest it), m: EN 15302's e0.
    pub e0: f64,
    /// Nominal rolling radius (m): EN 15302's r0.
    pub r0: f64,
    #[serde(skip)]
    lookup: Lookup,
}

/// Number of interpolated quantities per wheel.
const NW: usize = 13;
/// Per wheel for its secondary point: the gap, the barrier, then NW.
const NS: usize = 2 + NW;
/// Quantities: z, roll, delta_r, then NW per wheel (the touching points),
/// then NS per wheel (the secondary points).
const NQ: usize = 3 + 2 * NW + 2 * NS;
/// Where the secondary point of wheel w starts (its gap).
const fn second(w: usize) -> usize {
    3 + 2 * NW + w * NS
}
/// The rail position y_rail within a point's NW block.
const Y_RAIL: usize = 7;

/// One wheel's values from a lookup. Lengths m, angles rad, curvatures 1/m;
/// the meaning of each as in [`ContactPoint`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelLookup {
    /// Contact angle in the track plane.
    pub angle: f64,
    /// Contact angle in the wheelset's frame.
    pub angle_wheel: f64,
    /// Rolling radius.
    pub radius: f64,
    /// Contact point from the axle centre, wheelset frame (x, y, z).
    pub offset: [f64; 3],
    /// Contact position on the wheel profile and on the rail profile (their y).
    pub y_wheel: f64,
    pub y_rail: f64,
    /// Hertz's A, B.
    pub rel_curv: [f64; 2],
    /// Wheel curvatures (rolling, lateral) and the rail's lateral one.
    pub curv_wheel: [f64; 2],
    pub curv_rail: f64,
}

/// A lookup's result: the wheelset's height and roll at rigid contact,
/// Delta_r, and per wheel [left, right] its touching point and its
/// secondary point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TableLookup {
    pub z: f64,
    pub roll: f64,
    pub delta_r: f64,
    pub wheels: [WheelLookup; 2],
    /// Per wheel the secondary minimum of the gap with the smallest gap
    /// (the second entry of [`WheelContacts::points`](crate::WheelContacts)),
    /// where the point that will take over at a jump, or that had the
    /// contact before it, waits. Interpolated only where both ends of a
    /// segment have one on the same branch (its rail position moving less
    /// than 1.5 mm between them); elsewhere absent: `second_gap` is +inf
    /// and the point's fields 0.
    pub second: [WheelLookup; 2],
    /// Vertical gap of each secondary point at the rigid pose (m), +inf
    /// when absent.
    pub second_gap: [f64; 2],
    /// Each secondary point's [`ContactPoint::barrier`] (m; 0 when absent).
    pub second_barrier: [f64; 2],
}

/// Piecewise-linear cells over the uniform grid: `split[k]` is where cell k
/// changes from its left to its right segment (+inf without a jump).
#[derive(Debug, Clone, Default)]
struct Lookup {
    y0: f64,
    dy: f64,
    inv_dy: f64,
    split: Vec<f64>,
    /// Per cell: value at the cell's start and slope, left and right segment.
    left: Vec<[[f64; NQ]; 2]>,
    right: Vec<[[f64; NQ]; 2]>,
}

fn point_values(p: &ContactPoint) -> [f64; NW] {
    [
        p.angle,
        p.angle_wheel,
        p.radius,
        p.wheelset[0],
        p.wheelset[1],
        p.wheelset[2],
        p.y_wheel,
        p.y_rail,
        p.rel_curv[0],
        p.rel_curv[1],
        p.curv_wheel[0],
        p.curv_wheel[1],
        p.curv_rail,
    ]
}

/// The values of a solution: z, roll, Delta_r, the touching points and the
/// secondary ones (gap +inf and zeros when a wheel has none).
fn pack(s: &Solution) -> [f64; NQ] {
    let mut v = [0.0; NQ];
    let (l, r) = (s.wheels[0].primary(), s.wheels[1].primary());
    v[0] = s.z;
    v[1] = s.roll;
    v[2] = l.radius - r.radius;
    for (w, p) in [l, r].into_iter().enumerate() {
        let o = 3 + w * NW;
        v[o..o + NW].copy_from_slice(&point_values(p));
    }
    for (w, wheel) in s.wheels.iter().enumerate() {
        let o = second(w);
        match wheel.points.get(1) {
            Some(p) => {
                v[o] = p.gap;
                v[o + 1] = p.barrier;
                v[o + 2..o + NS].copy_from_slice(&point_values(p));
            }
            None => v[o] = f64::INFINITY,
        }
    }
    v
}

fn unpack(v: &[f64; NQ]) -> TableLookup {
    let wheel = |o: usize| WheelLookup {
        angle: v[o],
        angle_wheel: v[o + 1],
        radius: v[o + 2],
        offset: [v[o + 3], v[o + 4], v[o + 5]],
        y_wheel: v[o + 6],
        y_rail: v[o + 7],
        rel_curv: [v[o + 8], v[o + 9]],
        curv_wheel: [v[o + 10], v[o + 11]],
        curv_rail: v[o + 12],
    };
    TableLookup {
        z: v[0],
        roll: v[1],
        delta_r: v[2],
        wheels: [wheel(3), wheel(3 + NW)],
        second: [wheel(second(0) + 2), wheel(second(1) + 2)],
        second_gap: [v[second(0)], v[second(1)]],
        second_barrier: [v[second(0) + 1], v[second(1) + 1]],
    }
}

/// The linear segment through (ya, va) and (yb, vb), as value at `y_start`
/// and slope. A wheel's secondary point is kept only when both ends have
/// one and its rail position moves less than `branch` (m) between them:
/// else it is absent over the segment (gap +inf, slope 0, fields 0).
fn segment(
    ya: f64,
    va: &[f64; NQ],
    yb: f64,
    vb: &[f64; NQ],
    y_start: f64,
    branch: f64,
) -> [[f64; NQ]; 2] {
    let mut c0 = [0.0; NQ];
    let mut c1 = [0.0; NQ];
    let h = yb - ya;
    for i in 0..NQ {
        c1[i] = if h > 0.0 { (vb[i] - va[i]) / h } else { 0.0 };
        c0[i] = va[i] + c1[i] * (y_start - ya);
    }
    for w in 0..2 {
        let o = second(w);
        let same = va[o].is_finite()
            && vb[o].is_finite()
            && (va[o + 2 + Y_RAIL] - vb[o + 2 + Y_RAIL]).abs() < branch;
        if !same {
            c0[o..o + NS].fill(0.0);
            c1[o..o + NS].fill(0.0);
            c0[o] = f64::INFINITY;
        }
    }
    [c0, c1]
}

impl ContactTable {
    /// Solves the contact at every node of `grid` and locates the jumps.
    pub fn build(
        ws: &Wheelset,
        grid: Grid,
        yaw: f64,
        roll: Option<f64>,
    ) -> Result<Self, ContactError> {
        let ys = grid.nodes()?;
        if ys.len() < 2 {
            return Err(ContactError::Range(
                "a table needs at least two nodes".into(),
            ));
        }
        // Solve outwards from the node nearest 0, continuing the roll.
        let k0 = ys
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .map_or(0, |(k, _)| k);
        let mut sols: Vec<Option<Solution>> = vec![None; ys.len()];
        let mut guess = 0.0;
        for k in k0..ys.len() {
            let s = ws.solve_from(ys[k], yaw, roll, guess)?;
            guess = s.roll;
            sols[k] = Some(s);
        }
        guess = sols[k0].as_ref().map_or(0.0, |s| s.roll);
        for k in (0..k0).rev() {
            let s = ws.solve_from(ys[k], yaw, roll, guess)?;
            guess = s.roll;
            sols[k] = Some(s);
        }
        let solutions: Vec<Solution> = sols.into_iter().flatten().collect();
        let e0 = {
            let s = &solutions[k0];
            0.5 * (s.wheels[0].primary().track[1] - s.wheels[1].primary().track[1])
        };
        // Jumps: a large move of a touching point between two nodes that
        // stays large when the interval is halved down to ~1e-9 of a step.
        let mut jumps = Vec::new();
        let mut limits: Vec<(usize, f64, Solution, Solution)> = Vec::new();
        for k in 0..solutions.len() - 1 {
            for (w, side) in Side::BOTH.into_iter().enumerate() {
                let pa = solutions[k].wheels[w].primary().y_rail;
                let pb = solutions[k + 1].wheels[w].primary().y_rail;
                if (pb - pa).abs() < 0.2e-3f64.max(2.0 * grid.step) {
                    continue;
                }
                let (mut ya, mut yb) = (ys[k], ys[k + 1]);
                let (mut sa, mut sb) = (solutions[k].clone(), solutions[k + 1].clone());
                for _ in 0..24 {
                    let ym = 0.5 * (ya + yb);
                    let sm = ws.solve_from(ym, yaw, roll, 0.5 * (sa.roll + sb.roll))?;
                    let pm = sm.wheels[w].primary().y_rail;
                    let da = (pm - sa.wheels[w].primary().y_rail).abs();
                    let db = (sb.wheels[w].primary().y_rail - pm).abs();
                    if da > db {
                        yb = ym;
                        sb = sm;
                    } else {
                        ya = ym;
                        sa = sm;
                    }
                }
                let before = *sa.wheels[w].primary();
                let after = *sb.wheels[w].primary();
                if (after.y_rail - before.y_rail).abs() > 0.1e-3 {
                    jumps.push(Jump {
                        side,
                        y: 0.5 * (ya + yb),
                        width: yb - ya,
                        before,
                        after,
                    });
                    limits.push((k, 0.5 * (ya + yb), sa, sb));
                }
            }
        }
        let lookup = Lookup::new(&ys, &solutions, &limits);
        Ok(Self {
            grid,
            yaw,
            fixed_roll: roll,
            solutions,
            jumps,
            e0,
            r0: ws.placement.r_nom,
            lookup,
        })
    }

    /// The table's y range (m); lookups outside it are clamped to it.
    pub fn y_range(&self) -> (f64, f64) {
        (
            self.grid.from,
            self.lookup.y0 + self.lookup.dy * self.lookup.split.len() as f64,
        )
    }

    /// The rigid contact at lateral displacement `y` (m), interpolated
    /// linearly within a cell of the grid and on each side of a jump: O(1),
    /// no allocation. `y` outside the table is clamped to its range.
    #[inline]
    pub fn lookup(&self, y: f64) -> TableLookup {
        unpack(&self.lookup.eval(y))
    }

    /// Delta_r(y) alone, as [`ContactTable::lookup`] interpolates it.
    #[inline]
    pub fn delta_r(&self, y: f64) -> f64 {
        self.lookup.eval_one(y, 2)
    }
}

fn values(s: &Solution) -> [f64; NQ] {
    pack(s)
}

impl Lookup {
    fn new(ys: &[f64], sols: &[Solution], limits: &[(usize, f64, Solution, Solution)]) -> Self {
        let n = ys.len() - 1;
        let dy = (ys[n] - ys[0]) / n as f64;
        // A secondary point that moves on the rail by more than 1.5 mm
        // (or 5 steps) between two nodes is another one: distinct minima of
        // the benchmark set lie 3 mm and more apart, while one that is about
        // to vanish moves fast.
        let branch = 1.5e-3f64.max(5.0 * dy);
        let mut split = vec![f64::INFINITY; n];
        let mut left = Vec::with_capacity(n);
        let mut right = Vec::with_capacity(n);
        for k in 0..n {
            let (va, vb) = (values(&sols[k]), values(&sols[k + 1]));
            let y_start = ys[0] + k as f64 * dy;
            // One jump per cell: the first one found (two wheels jumping in
            // the same cell of a fine grid would need a finer grid).
            match limits.iter().find(|l| l.0 == k) {
                Some((_, yj, sa, sb)) => {
                    let (vm, vp) = (values(sa), values(sb));
                    split[k] = *yj;
                    left.push(segment(ys[k], &va, *yj, &vm, y_start, branch));
                    right.push(segment(*yj, &vp, ys[k + 1], &vb, y_start, branch));
                }
                None => {
                    let seg = segment(ys[k], &va, ys[k + 1], &vb, y_start, branch);
                    left.push(seg);
                    right.push(seg);
                }
            }
        }
        Self {
            y0: ys[0],
            dy,
            inv_dy: 1.0 / dy,
            split,
            left,
            right,
        }
    }

    #[inline]
    fn cell(&self, y: f64) -> (usize, f64, &[[f64; NQ]; 2]) {
        let n = self.split.len();
        let u = ((y - self.y0) * self.inv_dy).clamp(0.0, n as f64);
        let k = (u as usize).min(n - 1);
        let yc = y.clamp(self.y0, self.y0 + self.dy * n as f64);
        let local = yc - (self.y0 + k as f64 * self.dy);
        let seg = if yc < self.split[k] {
            &self.left[k]
        } else {
            &self.right[k]
        };
        (k, local, seg)
    }

    #[inline]
    fn eval(&self, y: f64) -> [f64; NQ] {
        let (_, local, seg) = self.cell(y);
        let mut v = [0.0; NQ];
        for i in 0..NQ {
            v[i] = seg[0][i] + seg[1][i] * local;
        }
        v
    }

    #[inline]
    fn eval_one(&self, y: f64, i: usize) -> f64 {
        let (_, local, seg) = self.cell(y);
        seg[0][i] + seg[1][i] * local
    }
}

/// Tables at several yaws: `lookup(y, yaw)` interpolates linearly between
/// the two tables whose yaws bracket `yaw` (clamped to the outer ones).
/// Every table must share one grid.
#[derive(Debug, Clone)]
pub struct YawTables {
    yaws: Vec<f64>,
    tables: Vec<ContactTable>,
}

impl YawTables {
    /// Builds a table at each of `yaws` (rad, strictly increasing).
    pub fn build(ws: &Wheelset, grid: Grid, yaws: &[f64]) -> Result<Self, ContactError> {
        if yaws.is_empty() || yaws.windows(2).any(|w| w[1] <= w[0]) {
            return Err(ContactError::Range(
                "yaws must be at least one value, strictly increasing".into(),
            ));
        }
        let tables = yaws
            .iter()
            .map(|&yaw| ContactTable::build(ws, grid, yaw, None))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            yaws: yaws.to_vec(),
            tables,
        })
    }

    /// The tables, in the order of their yaws.
    pub fn tables(&self) -> &[ContactTable] {
        &self.tables
    }

    /// The contact at lateral displacement `y` and `yaw`: O(1) in y, a
    /// search over the (few) yaws, no allocation.
    pub fn lookup(&self, y: f64, yaw: f64) -> TableLookup {
        let n = self.yaws.len();
        if n == 1 || yaw <= self.yaws[0] {
            return self.tables[0].lookup(y);
        }
        if yaw >= self.yaws[n - 1] {
            return self.tables[n - 1].lookup(y);
        }
        let i = self.yaws.partition_point(|&v| v <= yaw) - 1;
        let f = (yaw - self.yaws[i]) / (self.yaws[i + 1] - self.yaws[i]);
        let a = self.tables[i].lookup.eval(y);
        let b = self.tables[i + 1].lookup.eval(y);
        let mut v = [0.0; NQ];
        for k in 0..NQ {
            v[k] = a[k] + f * (b[k] - a[k]);
        }
        // A secondary point absent at either yaw is absent between them.
        for w in 0..2 {
            let o = second(w);
            if !(a[o].is_finite() && b[o].is_finite()) {
                v[o..o + NS].fill(0.0);
                v[o] = f64::INFINITY;
            }
        }
        unpack(&v)
    }
}
