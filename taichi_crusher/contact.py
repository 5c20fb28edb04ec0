"""PFC's linear contact law as small Taichi functions.

Springs in series (Itasca PFC3D 4.0, "linear contact model"):
    K_n = k_nA k_nB / (k_nA + k_nB),  K_s likewise,
with ball stiffness k_n = k_s = 4 R E and wall stiffness 1e13 N/m.
Normal force F_n = K_n delta (delta > 0 the overlap; no tension).
Shear force incremental: F_s <- rotate(F_s) + K_s v_t dt, capped
|F_s| <= mu F_n (Coulomb; the cap uses the spring force, as PFC does).
Viscous dashpots c = 2 beta sqrt(m_c K), m_c = m_A m_B / (m_A + m_B) (ball-wall:
m_c = m); the normal dashpot acts over the whole contact, tension included
(PFC's default dashpot mode, which gives e = exp(-pi beta / sqrt(1 - beta^2))
exactly); no shear dashpot while the contact slides.
"""
import taichi as ti


@ti.func
def series(ka, kb):
    """Stiffness of two springs in series, k_a k_b / (k_a + k_b)."""
    return ka * kb / (ka + kb)


@ti.func
def dashpot(beta, mc, k):
    """Viscous coefficient c = 2 beta sqrt(m_c k) (N s/m)."""
    return 2.0 * beta * ti.sqrt(mc * k)


@ti.func
def linear_law(n, delta, vrel, kn, ks, cn, cs, mu, fs_old, dt_inc):
    """Force on body A of a contact with body B.

    n: unit normal from A towards B; delta: overlap (> 0);
    vrel: velocity of B's material point at the contact relative to A's;
    kn, ks: contact stiffnesses; cn, cs: dashpot coefficients;
    fs_old: stored shear spring force on A; dt_inc: time over which vrel acts
    (the step, or 0 for a re-evaluation that must not load the spring).
    Returns (force on A, new stored shear force on A, 1 if sliding else 0).
    """
    vn = vrel.dot(n)
    vt = vrel - vn * n
    fn_spring = kn * delta
    # rotate the stored shear force into the current tangent plane, keeping its size
    fs = fs_old - fs_old.dot(n) * n
    old_size = fs_old.norm()
    new_size = fs.norm()
    if new_size > 0.0:
        fs *= old_size / new_size
    fs += ks * dt_inc * vt
    cap = mu * fn_spring
    size = fs.norm()
    sliding = 0
    shear = fs
    if size > cap:
        sliding = 1
        if size > 0.0:
            fs *= cap / size
        shear = fs
    else:
        shear = fs + cs * vt
    force = -(fn_spring - cn * vn) * n + shear
    return force, fs, sliding
