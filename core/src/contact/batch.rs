//! The contact law of [`super::law::resolve`] over a batch of up to L contacts in
//! structure-of-arrays form (DESIGN §2.2), written so that the compiler can vectorise it:
//! every sub-law is a loop over the lanes without branches (the clamps, the Coulomb cap,
//! the two spring forms and the unloading rescale are selects), and a square root is a
//! loop of its own.
//!
//! **Bits.** Each lane performs the scalar law's operations in the scalar law's order
//! (Rust never contracts a·b + c into a fused multiply-add, and the square root is
//! correctly rounded), so a lane's output and history are those of [`super::resolve`],
//! bit for bit (tested in `tests/tests/verify/law_batch.rs`). The selects compute both
//! sides and keep the one the scalar law's branch takes; a side that is not kept may be
//! NaN (0/0 in a padding lane) and is dropped.
//!
//! **Lanes.** [`LANES_F32`] and [`LANES_F64`] fill two 128-bit registers (one 256-bit
//! one); any L works. A batch holds the law's constants per lane, so contacts of
//! different material pairs and of different law choices mix in one batch. The square
//! roots that only some laws need (the unloading rescale, the rolling damping) run only
//! when a lane in use needs them.

use super::geometry::ContactGeometry;
use super::law::{ContactHistory, ContactOutput, Kinematics};
use super::mix::PairLaw;
use super::rolling::RollingState;
use super::tangential::TangentialState;
use crate::math::{Real, Vec2};

/// Lanes of an f32 batch (8 × 4 B).
pub const LANES_F32: usize = 8;
/// Lanes of an f64 batch (4 × 8 B).
pub const LANES_F64: usize = 4;

/// Up to L contacts, each as [`super::resolve`]'s arguments, one array per scalar: the
/// geometry, the bodies' velocities, the pair's constants and the contact's history.
/// After [`Self::resolve`] it also holds each contact's output and new history.
#[derive(Debug, Clone, Copy)]
pub struct LawBatch<R: Real, const L: usize> {
    len: usize,
    normal_x: [R; L],
    normal_y: [R; L],
    overlap: [R; L],
    r_star: [R; L],
    lever_i_x: [R; L],
    lever_i_y: [R; L],
    lever_j_x: [R; L],
    lever_j_y: [R; L],
    m_star: [R; L],
    rolling_inertia: [R; L],
    v_i_x: [R; L],
    v_i_y: [R; L],
    omega_i: [R; L],
    v_j_x: [R; L],
    v_j_y: [R; L],
    omega_j: [R; L],
    e_star: [R; L],
    normal_damping: [R; L],
    g_star: [R; L],
    tangential_damping: [R; L],
    friction: [R; L],
    rescales: [bool; L],
    stores_force: [bool; L],
    rolling_friction: [R; L],
    rolling_stiffness: [R; L],
    rolling_damping: [R; L],
    spring: [R; L],
    moment: [R; L],
    force_x: [R; L],
    force_y: [R; L],
    torque_i: [R; L],
    torque_j: [R; L],
    normal_force: [R; L],
    elastic_energy: [R; L],
    sliding: [bool; L],
}

impl<R: Real, const L: usize> Default for LawBatch<R, L> {
    fn default() -> Self {
        Self::new()
    }
}

impl<R: Real, const L: usize> LawBatch<R, L> {
    /// An empty batch (every lane zero).
    pub const fn new() -> Self {
        let z = [R::ZERO; L];
        LawBatch {
            len: 0,
            normal_x: z,
            normal_y: z,
            overlap: z,
            r_star: z,
            lever_i_x: z,
            lever_i_y: z,
            lever_j_x: z,
            lever_j_y: z,
            m_star: z,
            rolling_inertia: z,
            v_i_x: z,
            v_i_y: z,
            omega_i: z,
            v_j_x: z,
            v_j_y: z,
            omega_j: z,
            e_star: z,
            normal_damping: z,
            g_star: z,
            tangential_damping: z,
            friction: z,
            rescales: [false; L],
            stores_force: [false; L],
            rolling_friction: z,
            rolling_stiffness: z,
            rolling_damping: z,
            spring: z,
            moment: z,
            force_x: z,
            force_y: z,
            torque_i: z,
            torque_j: z,
            normal_force: z,
            elastic_energy: z,
            sliding: [false; L],
        }
    }

    /// Contacts in the batch.
    pub const fn len(&self) -> usize {
        self.len
    }

    /// True if the batch holds no contact.
    pub const fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// True if every lane is in use.
    pub const fn is_full(&self) -> bool {
        self.len >= L
    }

    /// Forget the contacts (the lanes keep their values, which the next contacts
    /// overwrite; a lane beyond [`Self::len`] is computed and ignored).
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Add a contact with [`super::resolve`]'s arguments (but `dt`, which
    /// [`Self::resolve`] takes); false, and nothing added, if the batch is full.
    #[inline(always)]
    pub fn push(
        &mut self,
        g: &ContactGeometry<R>,
        m_star: R,
        rolling_inertia: R,
        k: &Kinematics<R>,
        law: &PairLaw<R>,
        history: &ContactHistory<R>,
    ) -> bool {
        let l = self.len;
        let lane = |a: &mut [R; L], x: R| {
            if let Some(v) = a.get_mut(l) {
                *v = x;
            }
        };
        if l >= L {
            return false;
        }
        lane(&mut self.normal_x, g.normal.x);
        lane(&mut self.normal_y, g.normal.y);
        lane(&mut self.overlap, g.overlap);
        lane(&mut self.r_star, g.r_star);
        lane(&mut self.lever_i_x, g.lever_i.x);
        lane(&mut self.lever_i_y, g.lever_i.y);
        lane(&mut self.lever_j_x, g.lever_j.x);
        lane(&mut self.lever_j_y, g.lever_j.y);
        lane(&mut self.m_star, m_star);
        lane(&mut self.rolling_inertia, rolling_inertia);
        lane(&mut self.v_i_x, k.v_i.x);
        lane(&mut self.v_i_y, k.v_i.y);
        lane(&mut self.omega_i, k.omega_i);
        lane(&mut self.v_j_x, k.v_j.x);
        lane(&mut self.v_j_y, k.v_j.y);
        lane(&mut self.omega_j, k.omega_j);
        lane(&mut self.e_star, law.normal.e_star);
        lane(&mut self.normal_damping, law.normal.damping);
        lane(&mut self.g_star, law.tangential.g_star);
        lane(&mut self.tangential_damping, law.tangential.damping_ratio);
        lane(&mut self.friction, law.tangential.friction);
        lane(&mut self.rolling_friction, law.rolling.friction);
        lane(&mut self.rolling_stiffness, law.rolling.stiffness_factor);
        lane(&mut self.rolling_damping, law.rolling.damping_ratio);
        lane(&mut self.spring, history.tangential.spring);
        lane(&mut self.moment, history.rolling.moment);
        if let Some(v) = self.rescales.get_mut(l) {
            *v = law.tangential.model.rescales();
        }
        if let Some(v) = self.stores_force.get_mut(l) {
            *v = law.tangential.model.stores_force();
        }
        self.len = l + 1;
        true
    }

    /// The output of contact `lane` (as [`super::resolve`] returns it), after
    /// [`Self::resolve`]; `None` beyond [`Self::len`].
    #[inline(always)]
    pub fn output(&self, lane: usize) -> Option<ContactOutput<R>> {
        if lane >= self.len {
            return None;
        }
        Some(ContactOutput {
            force_on_i: Vec2::new(*self.force_x.get(lane)?, *self.force_y.get(lane)?),
            torque_on_i: *self.torque_i.get(lane)?,
            torque_on_j: *self.torque_j.get(lane)?,
            normal_force: *self.normal_force.get(lane)?,
            elastic_energy: *self.elastic_energy.get(lane)?,
            sliding: *self.sliding.get(lane)?,
        })
    }

    /// The history of contact `lane`: as pushed, or as [`Self::resolve`] leaves it;
    /// `None` beyond [`Self::len`].
    #[inline(always)]
    pub fn history(&self, lane: usize) -> Option<ContactHistory<R>> {
        if lane >= self.len {
            return None;
        }
        Some(ContactHistory {
            tangential: TangentialState {
                spring: *self.spring.get(lane)?,
            },
            rolling: RollingState {
                moment: *self.moment.get(lane)?,
            },
        })
    }

    /// True if some lane in use has `flag` set.
    #[inline]
    fn any_in_use(&self, flag: impl Fn(usize) -> bool) -> bool {
        (0..self.len.min(L)).any(flag)
    }

    /// Resolve every contact for a step of length `dt`: [`super::resolve`] lane by lane,
    /// each history advanced in place and each output kept for [`Self::output`].
    #[allow(
        clippy::indexing_slicing,
        reason = "every index is a lane l < L of an array of length L"
    )]
    #[inline]
    pub fn resolve(&mut self, dt: R) {
        // Relative kinematics (law.rs: v_rel = (v_i + ω_i ẑ × ℓ_i) − (v_j + ω_j ẑ × ℓ_j),
        // v_n = v_rel·n, v_t = v_rel·t with t = ẑ × n) and R* δ.
        let mut v_n = [R::ZERO; L];
        let mut v_t = [R::ZERO; L];
        let mut a = [R::ZERO; L];
        for l in 0..L {
            let (nx, ny) = (self.normal_x[l], self.normal_y[l]);
            let (wi, wj) = (self.omega_i[l], self.omega_j[l]);
            let vx = (self.v_i_x[l] + -wi * self.lever_i_y[l])
                - (self.v_j_x[l] + -wj * self.lever_j_y[l]);
            let vy =
                (self.v_i_y[l] + wi * self.lever_i_x[l]) - (self.v_j_y[l] + wj * self.lever_j_x[l]);
            v_n[l] = vx * nx + vy * ny;
            v_t[l] = vx * -ny + vy * nx;
            a[l] = self.r_star[l] * self.overlap[l];
        }
        sqrt_lanes(&mut a);

        // Normal (normal.rs): k_n = 4/3 E* a, S_n = 2 E* a, γ_n = damping √(S_n m*).
        let mut k_n = [R::ZERO; L];
        let mut gamma_n = [R::ZERO; L];
        for l in 0..L {
            let e = self.e_star[l];
            k_n[l] = R::FOUR_THIRDS * e * a[l];
            gamma_n[l] = R::TWO * e * a[l] * self.m_star[l];
        }
        sqrt_lanes(&mut gamma_n);
        let mut f_n = [R::ZERO; L];
        for l in 0..L {
            gamma_n[l] = self.normal_damping[l] * gamma_n[l];
            f_n[l] = (k_n[l] * self.overlap[l] - gamma_n[l] * v_n[l]).max(R::ZERO);
        }

        // Tangential (tangential.rs): the unloading rescale first, where a lane needs it.
        if self.any_in_use(|l| self.rescales.get(l).copied().unwrap_or(false)) {
            let mut ratio = [R::ZERO; L];
            for l in 0..L {
                let d = self.overlap[l];
                ratio[l] = d / (d + v_n[l] * dt);
            }
            sqrt_lanes(&mut ratio);
            for l in 0..L {
                let s = self.spring[l];
                let scaled = s * ratio[l];
                self.spring[l] = if self.rescales[l] && v_n[l] > R::ZERO {
                    scaled
                } else {
                    s
                };
            }
        }
        let mut f_t = [R::ZERO; L];
        for l in 0..L {
            let k_t = R::from_f64(8.0) * self.g_star[l] * a[l];
            let gamma_t = gamma_n[l] * self.tangential_damping[l];
            let limit = self.friction[l] * f_n[l];
            let (s, vt) = (self.spring[l], v_t[l]);
            // Total spring: ξ += v_t Δt, F = −k_t ξ − γ_t v_t. Elastic force:
            // F_e −= k_t v_t Δt, F = F_e − γ_t v_t.
            let xi = s + vt * dt;
            let fe = s - k_t * vt * dt;
            let stores = self.stores_force[l];
            let (state, trial) = if stores {
                (fe, fe - gamma_t * vt)
            } else {
                (xi, -k_t * xi - gamma_t * vt)
            };
            let sliding = trial.abs() > limit;
            let capped = limit * trial.signum_or_one();
            let force = if sliding { capped } else { trial };
            let reset = if stores {
                force
            } else if k_t > R::ZERO {
                -force / k_t
            } else {
                R::ZERO
            };
            self.spring[l] = if sliding { reset } else { state };
            self.sliding[l] = sliding;
            f_t[l] = force;
        }

        // Rolling (rolling.rs): k_r = 2.25 μ_r² k_n R*², |M_k| ≤ μ_r R* F_n.
        let mut k_r = [R::ZERO; L];
        let mut m_r = [R::ZERO; L];
        let mut below = [false; L];
        for l in 0..L {
            let r = self.r_star[l];
            k_r[l] = self.rolling_stiffness[l] * k_n[l] * r * r;
            let limit = self.rolling_friction[l] * r * f_n[l];
            let spin = self.omega_i[l] - self.omega_j[l];
            let m = (self.moment[l] - k_r[l] * spin * dt).clamp_to(-limit, limit);
            self.moment[l] = m;
            m_r[l] = m;
            below[l] = self.rolling_damping[l] > R::ZERO && m.abs() < limit;
        }
        if self.any_in_use(|l| below.get(l).copied().unwrap_or(false)) {
            let mut c_r = [R::ZERO; L];
            for l in 0..L {
                c_r[l] = self.rolling_inertia[l] * k_r[l];
            }
            sqrt_lanes(&mut c_r);
            for l in 0..L {
                let spin = self.omega_i[l] - self.omega_j[l];
                let damped = m_r[l] - self.rolling_damping[l] * R::TWO * c_r[l] * spin;
                m_r[l] = if below[l] { damped } else { m_r[l] };
            }
        }

        // The contact's force and torques (law.rs).
        for l in 0..L {
            let (nx, ny) = (self.normal_x[l], self.normal_y[l]);
            let fx = nx * f_n[l] + -ny * f_t[l];
            let fy = ny * f_n[l] + nx * f_t[l];
            self.force_x[l] = fx;
            self.force_y[l] = fy;
            let cross_i = self.lever_i_x[l] * fy - self.lever_i_y[l] * fx;
            let cross_j = self.lever_j_x[l] * fy - self.lever_j_y[l] * fx;
            self.torque_i[l] = cross_i + m_r[l];
            self.torque_j[l] = -cross_j - m_r[l];
            self.normal_force[l] = f_n[l];
            self.elastic_energy[l] = R::TWO_FIFTHS * k_n[l] * self.overlap[l] * self.overlap[l];
        }
    }
}

/// The engine's square root ([`Real::sqrt`]) of every lane.
#[inline]
fn sqrt_lanes<R: Real, const L: usize>(x: &mut [R; L]) {
    for v in x.iter_mut() {
        *v = v.sqrt();
    }
}
