"""Assembled S1 reference values of the trailer car that no single element
gives: w2.rz'' and the yaw damper forces (spec S1: -26.8721 rad/s^2,
yaw_damper_b2R -7970.63 N, yaw_damper_b1L -11458.35 N).

Independent of the Rust code: reuses the element formulas of
crates/ferrovia-elements/reference/trailer_car.py (written from the spec
alone, mpmath) and sums the yaw moments on w2 by hand:
- contact_w2{L,R}: T_x at (0, +-b0, -R0) gives -(+-b0) T_x, plus M_z;
  T_y and the normal force act at x = 0 (no yaw);
- flange_w2L: lateral at x = 0 (no yaw);
- prim_spring_w2{L,R}: x forces equal on both sides (w2.rz = 0), no net yaw;
- gyro_w2: M_z = -I_wy Omega0 w2.rx';
- pads on w2 at r_P = (s_2 r_f, +-b_d + sigma e_d, 0): -sigma f along y gives
  -sigma f r_Px, F_dpx gives -r_Py F_dpx;
- -omega x I omega = 0 (only w2.rx', w2.rz' nonzero, I diagonal, I_wx = I_wz).
Run: python3 crates/ferrovia-elements/reference/s1_reference.py (mpmath 1.3).
"""
import contextlib
import io
import os
import runpy

from mpmath import mpf

here = os.path.dirname(os.path.abspath(__file__))
ref = os.path.join(here, "trailer_car.py")
with contextlib.redirect_stdout(io.StringIO()):
    R = runpy.run_path(ref)

contact, pad, U, Vv, V, X, t = R["contact"], R["pad"], R["U"], R["Vv"], R["V"], R["X"], R["t"]
b0, R0, r_f, b_d, e_d, Om0 = R["b0"], R["R0"], R["r_f"], R["b_d"], R["e_d"], R["Om0"]
I_wy, I_wz = mpf(123), mpf(967)

i = 2
s = V * t - (X[0] - X[i - 1])
Mz = mpf(0)
for side in (1, -1):
    c = contact(side, U[i], Vv[i], s)
    Mz += -side * b0 * c["T_x"] + c["M_z"]
Mz += -I_wy * Om0 * Vv[i][3]
for d, sd in (("L", 1), ("R", -1)):
    for p, sp in (("a", 1), ("b", -1)):
        r = pad(i, d, p)
        rPx, rPy = r_f, sd * b_d + sp * e_d  # s_2 = +1
        Mz += -sp * r["f"] * rPx - rPy * r["F_dpx"]
print(f"w2.rz'' = {float(Mz / I_wz):.10g} rad/s^2 (spec -26.8721)")

# Yaw dampers: Delta' = x' of cb's point minus x' of the bogie's point,
# x' of a point r = x' + ry' r_z - rz' r_y; force -f_bl(Delta') on cb.
c1, c2, v0, d_yd = mpf("2.4525e6"), mpf("4.995e4"), mpf("0.004"), mpf("1.35")
cb_xd = mpf("0.01")
bogie_rzd = {1: mpf("0.02"), 2: mpf("0.005")}


def f_bl(v):
    return c1 * v if abs(v) < v0 else (1 if v > 0 else -1) * (c1 * v0 + c2 * (abs(v) - v0))


for k in (1, 2):
    for nm, sy in (("L", 1), ("R", -1)):
        dv = cb_xd - (-bogie_rzd[k] * sy * d_yd)
        print(f"yaw_damper_b{k}{nm} = {float(-f_bl(dv)):.10g} N")
