//! What loads the link besides its viscous friction (model.md §13):
//! gravity, Coulomb friction with stiction, and a one-sided wall. Each is
//! absent unless the preset declares it; with none the plant is §4's, bit
//! for bit.
//!
//! ```text
//! J·θ̈_l = −b·θ̇_l + G·(T1 + T2) − τ_g(θ_l) − τ_f(θ̇_l) − τ_env(θ_l, θ̇_l)
//! τ_g   = m·g·l_c·sin(θ_l + θ_0)
//! τ_f   = sgn(θ̇)·(F_c + (F_s − F_c)·exp(−(θ̇/v_s)²))   while sliding
//! τ_env = k_w·(θ_l − θ_w) + b_w·θ̇_l   while θ_l > θ_w, else 0
//! ```
//!
//! Friction is a sliding mode: while the link is stuck (θ̇ = 0 and the
//! other torques inside ±F_s) it stays at rest. The plant takes the mode
//! as a [`Motion`]; the simulator switches it by events.

/// A gravity load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gravity {
    /// m·g·l_c, N·m: the largest gravity torque (arm horizontal).
    pub moment_n_m: f64,
    /// θ_0, rad: the angle of θ_l = 0 from hanging down (π/2: a horizontal
    /// arm at θ_l = 0, the worst case).
    pub offset_rad: f64,
}

impl Gravity {
    /// τ_g at θ, N·m.
    #[inline]
    pub fn torque_n_m(&self, position_rad: f64) -> f64 {
        self.moment_n_m * (position_rad + self.offset_rad).sin()
    }

    /// dτ_g/dθ at θ, N·m/rad (the gravity stiffness).
    pub fn stiffness_n_m_per_rad(&self, position_rad: f64) -> f64 {
        self.moment_n_m * (position_rad + self.offset_rad).cos()
    }
}

/// A one-sided wall the link presses into beyond θ_w.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// θ_w, rad.
    pub position_rad: f64,
    /// k_w, N·m/rad.
    pub stiffness_n_m_per_rad: f64,
    /// b_w, N·m·s/rad (acting only in contact).
    pub damping_n_m_s_per_rad: f64,
}

impl Wall {
    /// τ_env at (θ, θ̇), N·m.
    #[inline]
    pub fn torque_n_m(&self, position_rad: f64, velocity_rad_s: f64) -> f64 {
        let penetration = position_rad - self.position_rad;
        if penetration > 0.0 {
            self.stiffness_n_m_per_rad * penetration + self.damping_n_m_s_per_rad * velocity_rad_s
        } else {
            0.0
        }
    }
}

/// Coulomb friction with stiction and an optional Stribeck curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction {
    /// F_c, N·m: the sliding friction at speed.
    pub coulomb_n_m: f64,
    /// F_s ≥ F_c, N·m: the largest torque the stuck link resists.
    pub stiction_n_m: f64,
    /// v_s, rad/s: the Stribeck velocity over which sliding friction falls
    /// from F_s to F_c (`None`: F_c as soon as the link slides).
    pub stribeck_velocity_rad_s: Option<f64>,
}

impl Friction {
    /// |τ_f| while sliding at speed |θ̇|, N·m.
    #[inline]
    pub fn sliding_n_m(&self, speed_rad_s: f64) -> f64 {
        match self.stribeck_velocity_rad_s {
            Some(v_s) => {
                let r = speed_rad_s / v_s;
                self.coulomb_n_m + (self.stiction_n_m - self.coulomb_n_m) * (-r * r).exp()
            }
            None => self.coulomb_n_m,
        }
    }
}

/// How the link moves, as far as friction is concerned: the plant's mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Motion {
    /// Friction opposes sgn(θ̇) (0 at θ̇ = 0): no sliding mode. The mode of
    /// every analysis, and of the simulation of a link without friction.
    #[default]
    Free,
    /// Sliding in one direction (+1 or −1), friction opposing it; the mode
    /// ends when θ̇ reaches 0.
    Sliding(i8),
    /// Stuck: θ̇ = 0 and θ held, while the other torques stay inside ±F_s.
    Stuck,
}

impl Motion {
    /// The direction friction opposes at velocity θ̇ in this mode (0: none).
    #[inline]
    pub fn direction(self, velocity_rad_s: f64) -> f64 {
        match self {
            Motion::Free => {
                if velocity_rad_s > 0.0 {
                    1.0
                } else if velocity_rad_s < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            Motion::Sliding(d) => f64::from(d),
            Motion::Stuck => 0.0,
        }
    }
}

/// The loads the preset declares.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Load {
    /// Gravity, if any.
    pub gravity: Option<Gravity>,
    /// The wall, if any.
    pub wall: Option<Wall>,
    /// Coulomb friction with stiction, if any.
    pub friction: Option<Friction>,
}

impl Load {
    /// Whether nothing loads the link (§4's plant).
    pub fn is_none(&self) -> bool {
        self.gravity.is_none() && self.wall.is_none() && self.friction.is_none()
    }

    /// τ_f in `motion` at θ̇, N·m (0 without friction, and while stuck:
    /// the stuck link's friction is whatever holds it).
    #[inline]
    pub fn friction_n_m(&self, motion: Motion, velocity_rad_s: f64) -> f64 {
        match &self.friction {
            Some(f) => motion.direction(velocity_rad_s) * f.sliding_n_m(velocity_rad_s.abs()),
            None => 0.0,
        }
    }

    /// τ_g + τ_env at (θ, θ̇), N·m: the torque the loads take from the link.
    #[inline]
    pub fn torque_n_m(&self, position_rad: f64, velocity_rad_s: f64) -> f64 {
        let mut torque = 0.0;
        if let Some(g) = &self.gravity {
            torque += g.torque_n_m(position_rad);
        }
        if let Some(w) = &self.wall {
            torque += w.torque_n_m(position_rad, velocity_rad_s);
        }
        torque
    }

    /// d(τ_g + τ_env)/dθ at rest at θ, N·m/rad (the wall's one side: its
    /// stiffness beyond θ_w).
    pub fn stiffness_n_m_per_rad(&self, position_rad: f64) -> f64 {
        let gravity = self
            .gravity
            .map_or(0.0, |g| g.stiffness_n_m_per_rad(position_rad));
        let wall = self
            .wall
            .filter(|w| position_rad > w.position_rad)
            .map_or(0.0, |w| w.stiffness_n_m_per_rad);
        gravity + wall
    }

    /// d(τ_g + τ_env)/dθ̇ at rest at θ, N·m·s/rad: the wall's damping in
    /// contact (beyond θ_w), 0 otherwise.
    pub fn damping_n_m_s_per_rad(&self, position_rad: f64) -> f64 {
        self.wall
            .filter(|w| position_rad > w.position_rad)
            .map_or(0.0, |w| w.damping_n_m_s_per_rad)
    }
}
