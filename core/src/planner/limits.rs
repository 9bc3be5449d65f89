//! Safety limits of a plan: the torquer's ω limit and a hop-speed cap below escape.

use super::types::{Input, PlanError, positive};

/// Safety limits: |ω| ≤ `omega_max_rad_s` and hop speed ≤ `escape_fraction` × the local
/// escape speed. Validated on construction.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Limits {
    omega_max_rad_s: f32,
    escape_speed_m_s: f32,
    escape_fraction: f32,
}

impl Limits {
    /// Builds the limits.
    ///
    /// # Errors
    /// [`PlanError::InvalidInput`] unless `omega_max_rad_s` and `escape_speed_m_s` are
    /// finite and > 0 and `escape_fraction` is in (0, 1].
    ///
    /// # Examples
    /// ```
    /// use hop_core::planner::Limits;
    /// let l = Limits::new(2000.0, 0.2, 0.5).unwrap();
    /// assert_eq!(l.max_speed_m_s(), 0.1);
    /// assert!(Limits::new(2000.0, 0.2, 1.5).is_err());
    /// ```
    pub fn new(
        omega_max_rad_s: f32,
        escape_speed_m_s: f32,
        escape_fraction: f32,
    ) -> Result<Limits, PlanError> {
        positive(omega_max_rad_s, Input::OmegaLimit)?;
        positive(escape_speed_m_s, Input::EscapeSpeed)?;
        let f = positive(escape_fraction, Input::EscapeFraction)?;
        if f > 1.0 {
            return Err(PlanError::InvalidInput(Input::EscapeFraction));
        }
        Ok(Limits {
            omega_max_rad_s,
            escape_speed_m_s,
            escape_fraction,
        })
    }

    /// Torquer |ω| limit, rad/s.
    pub fn omega_max_rad_s(&self) -> f32 {
        self.omega_max_rad_s
    }

    /// Local escape speed, m/s.
    pub fn escape_speed_m_s(&self) -> f32 {
        self.escape_speed_m_s
    }

    /// Fraction of the escape speed allowed.
    pub fn escape_fraction(&self) -> f32 {
        self.escape_fraction
    }

    /// Highest allowed hop speed, m/s.
    pub fn max_speed_m_s(&self) -> f32 {
        self.escape_fraction * self.escape_speed_m_s
    }

    /// True if a launch velocity respects the speed cap (both the stated speed and
    /// |(v_x, v_y)|, whichever is larger).
    pub(crate) fn speed_ok(&self, speed: f32, vx: f32, vy: f32) -> bool {
        let cap = self.max_speed_m_s();
        speed <= cap && vx * vx + vy * vy <= cap * cap
    }
}

/// Escape speed √(2 g R) at the surface of a spherical body of surface gravity g and
/// radius R; `None` unless both are finite and > 0.
///
/// # Examples
/// ```
/// // A 500 m asteroid with g = 1e-4 m/s²: 0.316 m/s.
/// let v = hop_core::planner::escape_speed(1e-4, 500.0).unwrap();
/// assert!((v - 0.3162).abs() < 1e-3);
/// ```
pub fn escape_speed(g_m_s2: f32, radius_m: f32) -> Option<f32> {
    let ok = |x: f32| x.is_finite() && x > 0.0;
    if ok(g_m_s2) && ok(radius_m) {
        let v = libm::sqrtf(2.0 * g_m_s2 * radius_m);
        ok(v).then_some(v)
    } else {
        None
    }
}
