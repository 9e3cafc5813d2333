//! Every physical and numerical constant of the simulator, in one named, serialisable preset.
//!
//! The defaults are those of 2D-VSR-Sim v1.2.1 (Medvet et al., `ericmedvet/2dhmsr` tag `v1.2.1`) running on
//! dyn4j 3.3.0, as read from their source (see `shared/docs/SIM-REFERENCE.md` §1–§3) and fixed in
//! `shared/docs/SIM-MODEL.md`. A run records the preset it used, so changing a constant is explicit.

use serde::{Deserialize, Serialize};

/// All constants of a simulation: voxel geometry and masses, springs, contacts, the solver and the
/// stability limits, plus the archive's descriptor bounds.
///
/// Units: metres, kilograms, seconds, radians, hertz. Build the paper's preset with
/// [`Preset::vsr2d_v121`] (also [`Default`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Preset {
    /// Name recorded with results (`"vsr2d-v1.2.1"` for the default).
    pub name: String,
    /// Voxel side `s` in m (2D-VSR-Sim `Voxel.SIDE_LENGTH` = 3).
    pub voxel_side_m: f64,
    /// Corner-square side as a fraction of the voxel side (`MASS_SIDE_LENGTH_RATIO` = 0.3, so 0.9 m).
    pub square_side_ratio: f64,
    /// Mass of each corner square in kg. v1.2.1 sets fixture density to mass/4 = 0.25 without dividing
    /// by the square's area (0.81 m²), so each square weighs 0.25 · 0.81 = 0.2025 kg: the reference's
    /// mass bug, kept on purpose because the paper ran with it.
    pub square_mass_kg: f64,
    /// Soft-spring frequency in Hz (dyn4j `DistanceJoint.setFrequency`, 2D-VSR-Sim `SPRING_F` = 8).
    pub spring_frequency_hz: f64,
    /// Soft-spring damping ratio (dyn4j `DistanceJoint.setDampingRatio`, `SPRING_D` = 0.3).
    pub spring_damping_ratio: f64,
    /// Actuation range: u = ±1 targets area ratio 1 ∓ δ (`AREA_RATIO_MAX_DELTA` = 0.25).
    pub area_delta: f64,
    /// Whether the four rope (minimum-distance) joints per voxel are built (`LIMIT_CONTRACTION_FLAG`).
    pub ropes: bool,
    /// Rope lower limit between side-adjacent square centres, as a multiple of the square side (1 → 0.9 m).
    pub rope_min_ratio: f64,
    /// Linear damping per body in 1/s: v ← v · clamp(1 − dt·d, 0, 1) each step (dyn4j `Body.linearDamping`).
    pub linear_damping: f64,
    /// Angular damping per body in 1/s, applied like the linear one.
    pub angular_damping: f64,
    /// Gravity along y in m/s² (dyn4j default −9.8).
    pub gravity_mps2: f64,
    /// Time step in s (dyn4j `Settings.stepFrequency` default 1/60).
    pub dt_s: f64,
    /// Friction coefficient of the voxel squares' fixtures (`FRICTION` = 100).
    pub friction_voxel: f64,
    /// Friction coefficient of the ground fixtures (dyn4j `BodyFixture` default 0.2).
    pub friction_ground: f64,
    /// Restitution of the voxel squares (`RESTITUTION` = 0.1).
    pub restitution_voxel: f64,
    /// Restitution of the ground (dyn4j default 0).
    pub restitution_ground: f64,
    /// Restitution applies only when the approach speed exceeds this, m/s (dyn4j `restitutionVelocity` = 1).
    pub restitution_velocity_mps: f64,
    /// Velocity iterations of the sequential-impulse solver (dyn4j default 10).
    pub velocity_iterations: usize,
    /// Maximum position iterations (dyn4j default 10; stops early when solved).
    pub position_iterations: usize,
    /// Whether accumulated impulses carry over between steps (dyn4j `warmStartingEnabled`).
    pub warm_starting: bool,
    /// Baumgarte factor of the position correction (dyn4j `baumgarte` = 0.2).
    pub baumgarte: f64,
    /// Allowed penetration / linear slop in m (dyn4j `linearTolerance` = 0.005).
    pub linear_slop_m: f64,
    /// Maximum linear position correction per iteration in m (dyn4j `maximumLinearCorrection` = 0.2).
    pub max_linear_correction_m: f64,
    /// Maximum translation of a body in one step in m (dyn4j `maximumTranslation` = 2).
    pub max_translation_m: f64,
    /// Maximum rotation of a body in one step in rad (dyn4j `maximumRotation` = π/2).
    pub max_rotation_rad: f64,
    /// The robot starts with its lowest point this far above the highest terrain point under it (m).
    pub start_clearance_m: f64,
    /// Blow-up detector: a body (centre of mass) faster than this, m/s, aborts the evaluation with
    /// an error. 50 m/s: under square-wave actuation the corner squares of the reference model
    /// legitimately reach ~30 m/s for an instant (measured: the stiff soft springs snap to a new
    /// rest length within a few steps), while the robot itself stays far below 10 m/s; a diverging
    /// solver exceeds any such bound within a few steps.
    pub max_body_speed_mps: f64,
    /// Stability limit, m: a square corner deeper than this inside the ground (its distance to the
    /// terrain profile) aborts the evaluation with an error. Tested every step cheaply through the
    /// contact depths, exactly only when a contact is that deep. 2D-VSR-Sim's transient
    /// penetrations reach 0.36 (SIM-REFERENCE §10).
    pub max_penetration_m: f64,
    /// Archive bounds `[[squish_min, squish_max], [wobble_min, wobble_max]]` in m² and rad² for the
    /// 10×10 grid (values outside are clipped into the edge cells). From `vsr calibrate --samples
    /// 1000 --seed 1` (1000 random genomes on each of the six paper terrains, 25-s episodes): the
    /// 95th percentiles over all 6000 evaluations, rounded up to two digits — squish 1.359 → 1.4 m²,
    /// wobble 0.138 → 0.14 rad² (the wobble tail, robots pitching past 90°, reaches 2.2 rad² and is
    /// clipped into the top row). 2D-VSR-Sim's own runs: squish p50/p99 0.36/1.53, wobble 0.024/1.03.
    pub descriptor_bounds: [[f64; 2]; 2],
}

impl Preset {
    /// The paper's physics: 2D-VSR-Sim v1.2.1 defaults on dyn4j 3.3.0 (SIM-REFERENCE §1.1, §3.2).
    pub fn vsr2d_v121() -> Self {
        Preset {
            name: "vsr2d-v1.2.1".to_string(),
            voxel_side_m: 3.0,
            square_side_ratio: 0.3,
            square_mass_kg: 0.2025,
            spring_frequency_hz: 8.0,
            spring_damping_ratio: 0.3,
            area_delta: 0.25,
            ropes: true,
            rope_min_ratio: 1.0,
            linear_damping: 1.0,
            angular_damping: 1.0,
            gravity_mps2: -9.8,
            dt_s: 1.0 / 60.0,
            friction_voxel: 100.0,
            friction_ground: 0.2,
            restitution_voxel: 0.1,
            restitution_ground: 0.0,
            restitution_velocity_mps: 1.0,
            velocity_iterations: 10,
            position_iterations: 10,
            warm_starting: true,
            baumgarte: 0.2,
            linear_slop_m: 0.005,
            max_linear_correction_m: 0.2,
            max_translation_m: 2.0,
            max_rotation_rad: std::f64::consts::FRAC_PI_2,
            start_clearance_m: 1.0,
            max_body_speed_mps: 50.0,
            max_penetration_m: 0.5,
            descriptor_bounds: [[0.0, 1.4], [0.0, 0.14]],
        }
    }

    /// Side of a corner square in m (s · ratio = 0.9 in v1.2.1).
    pub fn square_side_m(&self) -> f64 {
        self.voxel_side_m * self.square_side_ratio
    }

    /// Moment of inertia of one corner square about its centre, kg·m²: m·(w² + h²)/12 (0.027337 in v1.2.1).
    pub fn square_inertia(&self) -> f64 {
        let a = self.square_side_m();
        self.square_mass_kg * (2.0 * a * a) / 12.0
    }

    /// Friction between a voxel square and the ground: √(μ_voxel · μ_ground) (dyn4j `CoefficientMixer`).
    pub fn friction_voxel_ground(&self) -> f64 {
        (self.friction_voxel * self.friction_ground).sqrt()
    }

    /// Friction between two voxel squares: √(μ · μ) = μ.
    pub fn friction_voxel_voxel(&self) -> f64 {
        self.friction_voxel
    }

    /// Restitution between voxel and ground: max(e1, e2) (dyn4j `CoefficientMixer`).
    pub fn restitution_voxel_ground(&self) -> f64 {
        self.restitution_voxel.max(self.restitution_ground)
    }

    /// Checks that every constant is finite and in a range the solver can work with.
    pub fn validate(&self) -> Result<(), String> {
        let pos = [
            ("voxel_side_m", self.voxel_side_m),
            ("square_side_ratio", self.square_side_ratio),
            ("square_mass_kg", self.square_mass_kg),
            ("spring_frequency_hz", self.spring_frequency_hz),
            ("dt_s", self.dt_s),
            ("max_body_speed_mps", self.max_body_speed_mps),
            ("max_penetration_m", self.max_penetration_m),
            ("max_translation_m", self.max_translation_m),
            ("max_rotation_rad", self.max_rotation_rad),
        ];
        for (n, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("preset field {n} must be finite and > 0, got {v}"));
            }
        }
        let nonneg = [
            ("spring_damping_ratio", self.spring_damping_ratio),
            ("area_delta", self.area_delta),
            ("linear_damping", self.linear_damping),
            ("angular_damping", self.angular_damping),
            ("friction_voxel", self.friction_voxel),
            ("friction_ground", self.friction_ground),
            ("restitution_voxel", self.restitution_voxel),
            ("restitution_ground", self.restitution_ground),
            ("restitution_velocity_mps", self.restitution_velocity_mps),
            ("baumgarte", self.baumgarte),
            ("linear_slop_m", self.linear_slop_m),
            ("max_linear_correction_m", self.max_linear_correction_m),
            ("start_clearance_m", self.start_clearance_m),
            ("rope_min_ratio", self.rope_min_ratio),
        ];
        for (n, v) in nonneg {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("preset field {n} must be finite and >= 0, got {v}"));
            }
        }
        if !self.gravity_mps2.is_finite() {
            return Err("preset field gravity_mps2 must be finite".into());
        }
        if self.square_side_ratio >= 0.5 {
            return Err("preset field square_side_ratio must be < 0.5".into());
        }
        if self.area_delta >= 1.0 {
            return Err("preset field area_delta must be < 1".into());
        }
        Ok(())
    }
}

impl Default for Preset {
    fn default() -> Self {
        Self::vsr2d_v121()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn v121_derived_constants() {
        let p = Preset::vsr2d_v121();
        assert!((p.square_side_m() - 0.9).abs() < 1e-12);
        assert!((p.square_inertia() - 0.0273375).abs() < 1e-9);
        assert!((p.friction_voxel_ground() - 4.472135955).abs() < 1e-6);
        assert!(p.validate().is_ok());
        let mut bad = p.clone();
        bad.dt_s = f64::NAN;
        assert!(bad.validate().is_err());
    }
}
