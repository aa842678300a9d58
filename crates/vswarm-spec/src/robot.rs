//! The swarm robot: a Thymio II carrying a Raspberry Pi, a camera and a TPU on a scaffold.

use serde::{Deserialize, Serialize};

use crate::error::{SpecError, check_positive, check_range};

/// A robot model (`robot_models/*.toml`). Body coordinates: origin at the middle of the wheel axle,
/// x forward, y to the left, z up.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotModel {
    pub name: String,
    pub body: Body,
    pub wheels: WheelSpec,
    pub motors: MotorSpec,
    pub contact: ContactSpec,
    pub ir: IrSpec,
    pub camera: CameraSpec,
    pub detector: DetectorSpec,
}

/// Shape and mass of the robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Convex footprint polygon in body coordinates, m, counter-clockwise.
    pub footprint: Vec<[f64; 2]>,
    /// Height of the Thymio's own body, m.
    pub thymio_height_m: f64,
    /// Total height with the scaffold, m.
    pub height_m: f64,
    pub mass_kg: f64,
    /// Moment of inertia about the vertical axis through the centre of mass, kg m^2.
    pub inertia_kg_m2: f64,
    /// Centre of mass in body coordinates, m.
    pub centre_of_mass: [f64; 2],
    /// IR reflectivity of the body relative to white paper (1), as other robots' sensors see it.
    pub ir_reflectivity: f64,
}

/// Wheels and their contact with the floor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelSpec {
    pub radius_m: f64,
    /// Lateral distance between the wheels' floor contacts used by the model, m.
    pub track_m: f64,
    /// Share of the weight carried by the two wheels; the rest rests on the sliding skids.
    pub load_fraction: f64,
    /// Wheel-floor friction coefficient (longitudinal and lateral).
    pub friction: f64,
    /// Friction coefficient of the sliding skids on the floor.
    pub skid_friction: f64,
    /// Skid contact points in body coordinates, m.
    pub skids: Vec<[f64; 2]>,
}

/// The motor units' speed regulation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorSpec {
    /// Wheel surface speed per forward motor unit, mm/s.
    pub forward_mm_s_per_unit: f64,
    /// Wheel surface speed per backward motor unit, mm/s.
    pub backward_mm_s_per_unit: f64,
    /// Spin rate per unit with (n, -n), deg/s (used by the onboard avoidance timing).
    pub spin_deg_s_per_unit: f64,
    /// Targets are clamped to +-this.
    pub saturation_units: f64,
    /// First-order lag of the regulated wheel speed, s.
    pub time_constant_s: f64,
    /// Per-robot calibration spread: each robot's speed gain is drawn uniformly within +-this.
    pub calibration_spread: f64,
}

/// Contacts of the body with walls and other robots.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    pub friction: f64,
    pub restitution: f64,
}

/// The horizontal IR proximity sensors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IrSpec {
    pub update_hz: f64,
    pub range_m: f64,
    /// Height of the sensors above the floor, m.
    pub height_m: f64,
    /// Angle between the centre ray and each side ray, degrees.
    pub ray_spread_deg: f64,
    pub response: IrResponse,
    /// Absolute Gaussian noise, raw units.
    pub noise_sigma: f64,
    /// Relative Gaussian noise, fraction of the value.
    pub noise_relative: f64,
    /// Values are clamped to [0, max_value].
    pub max_value: f64,
    pub sensors: Vec<IrSensorPose>,
}

/// The response of one ray to an obstacle at distance x.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum IrResponse {
    /// Enki: `F(x) = m (c - x0^2) / (x^2 - 2 x0 x + c)`, x in cm, clamped to m below x0.
    Enki { m: f64, x0_cm: f64, c_cm2: f64 },
    /// A measured table, linearly interpolated, 0 beyond the last distance.
    Table {
        distances_cm: Vec<f64>,
        values: Vec<f64>,
    },
}

/// One IR sensor's position and direction in body coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IrSensorPose {
    pub x_m: f64,
    pub y_m: f64,
    pub heading_rad: f64,
}

/// The camera: where it sits, its raw lens and the unwarped frame the detector sees.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    pub mount: CameraMount,
    pub width_px: u32,
    pub height_px: u32,
    /// Frames per second of the vision loop.
    pub rate_hz: f64,
    /// The raw camera frame's lens model.
    pub fisheye: Projection,
    /// The unwarped frame's mapping of directions to pixels.
    pub unwarped: Projection,
}

/// How a frame maps viewing directions to pixels. Camera axes: x right, y down, z forward.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "projection", rename_all = "snake_case", deny_unknown_fields)]
pub enum Projection {
    /// Central perspective: `u = cx + fx x / z`, `v = cy + fy y / z`.
    Pinhole { fx: f64, fy: f64, cx: f64, cy: f64 },
    /// A cylinder around the camera's vertical axis: `u = cx + fx atan2(x, z)`,
    /// `v = cy + fy y / hypot(x, z)`. The robots' unwarped frames are of this kind.
    Cylindrical { fx: f64, fy: f64, cx: f64, cy: f64 },
    /// Kannala-Brandt fisheye: the angle theta off the axis maps to the radius
    /// `theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)` in focal units.
    KannalaBrandt {
        fx: f64,
        fy: f64,
        cx: f64,
        cy: f64,
        k: [f64; 4],
    },
}

impl Projection {
    /// Focal lengths `(fx, fy)` and principal point `(cx, cy)`, px.
    pub fn intrinsics(&self) -> (f64, f64, f64, f64) {
        match *self {
            Projection::Pinhole { fx, fy, cx, cy }
            | Projection::Cylindrical { fx, fy, cx, cy }
            | Projection::KannalaBrandt { fx, fy, cx, cy, .. } => (fx, fy, cx, cy),
        }
    }

    pub(crate) fn validate(&self, key: &str) -> Result<(), SpecError> {
        let (fx, fy, cx, cy) = self.intrinsics();
        check_positive(&format!("{key}.fx"), fx, 1e5)?;
        check_positive(&format!("{key}.fy"), fy, 1e5)?;
        check_range(&format!("{key}.cx"), cx, -1e5, 1e5)?;
        check_range(&format!("{key}.cy"), cy, -1e5, 1e5)?;
        if let Projection::KannalaBrandt { k, .. } = self {
            for (i, ki) in k.iter().enumerate() {
                check_range(&format!("{key}.k[{i}]"), *ki, -10.0, 10.0)?;
            }
        }
        Ok(())
    }
}

/// Camera pose on the robot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraMount {
    pub x_m: f64,
    pub y_m: f64,
    pub height_m: f64,
    /// Pitch, positive looking up, degrees.
    pub pitch_deg: f64,
}

/// The onboard detector's settings and the oracle's error model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectorSpec {
    /// Path of the TFLite model, relative to the project root.
    pub model_path: String,
    pub score_threshold: f64,
    pub max_detections: usize,
    pub reach: DetectorReachSpec,
    pub errors: DetectorErrorSpec,
    /// A fitted perception file (`fit-detector`) the oracle draws its detections from instead of
    /// `reach` and `errors`; unset in robot model files, set by `--perception FILE.toml`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fitted: Option<std::path::PathBuf>,
}

/// How far the real detector sees and how small a box it reports: the oracle's geometric boxes
/// are widened to the minimum size and dropped beyond the range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectorReachSpec {
    /// Robots farther than this (camera to axle) are not detected, m.
    pub max_range_m: f64,
    /// Narrower or lower boxes are widened about their centre to this size, px.
    pub min_box_px: f64,
}

/// Detection errors the oracle can imitate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectorErrorSpec {
    pub enabled: bool,
    /// Miss probability of a box of `reference_width_px` or wider.
    pub miss_probability: f64,
    /// Miss probability grows to 1 as the width falls to `min_width_px`.
    pub reference_width_px: f64,
    pub min_width_px: f64,
    /// Extra miss probability for boxes touching the image's left or right edge.
    pub edge_miss_probability: f64,
    /// Gaussian jitter of every box edge, px.
    pub jitter_px: f64,
    /// Mean number of false positives per frame.
    pub false_positives_per_frame: f64,
    /// Score reported for oracle boxes.
    pub score: f64,
}

impl RobotModel {
    /// Checks the description for physical sense.
    pub fn validate(&self) -> Result<(), SpecError> {
        let b = &self.body;
        if b.footprint.len() < 3 {
            return Err(SpecError::invalid(
                "body.footprint",
                format!(
                    "{} points: expected a polygon of at least 3",
                    b.footprint.len()
                ),
            ));
        }
        for p in &b.footprint {
            check_range("body.footprint", p[0], -1.0, 1.0)?;
            check_range("body.footprint", p[1], -1.0, 1.0)?;
        }
        for x in b.centre_of_mass {
            check_range("body.centre_of_mass", x, -1.0, 1.0)?;
        }
        check_positive("body.thymio_height_m", b.thymio_height_m, 2.0)?;
        check_positive("body.height_m", b.height_m, 2.0)?;
        check_positive("body.mass_kg", b.mass_kg, 100.0)?;
        check_positive("body.inertia_kg_m2", b.inertia_kg_m2, 10.0)?;
        check_range("body.ir_reflectivity", b.ir_reflectivity, 0.0, 2.0)?;
        let w = &self.wheels;
        check_positive("wheels.radius_m", w.radius_m, 1.0)?;
        check_positive("wheels.track_m", w.track_m, 2.0)?;
        check_range("wheels.load_fraction", w.load_fraction, 0.01, 1.0)?;
        check_range("wheels.friction", w.friction, 0.0, 5.0)?;
        check_range("wheels.skid_friction", w.skid_friction, 0.0, 5.0)?;
        for x in w.skids.iter().flatten() {
            check_range("wheels.skids", *x, -1.0, 1.0)?;
        }
        if w.skids.len() > 4 {
            return Err(SpecError::invalid(
                "wheels.skids",
                format!("{} skids: at most 4 are supported", w.skids.len()),
            ));
        }
        if w.load_fraction < 1.0 && w.skids.is_empty() {
            return Err(SpecError::invalid(
                "wheels.skids",
                "no skids, but wheels.load_fraction < 1 leaves weight to carry",
            ));
        }
        let m = &self.motors;
        check_positive(
            "motors.forward_mm_s_per_unit",
            m.forward_mm_s_per_unit,
            10.0,
        )?;
        check_positive(
            "motors.backward_mm_s_per_unit",
            m.backward_mm_s_per_unit,
            10.0,
        )?;
        check_positive("motors.spin_deg_s_per_unit", m.spin_deg_s_per_unit, 10.0)?;
        check_positive("motors.saturation_units", m.saturation_units, 32767.0)?;
        check_range("motors.time_constant_s", m.time_constant_s, 0.0, 10.0)?;
        check_range("motors.calibration_spread", m.calibration_spread, 0.0, 0.5)?;
        check_range("contact.friction", self.contact.friction, 0.0, 5.0)?;
        check_range("contact.restitution", self.contact.restitution, 0.0, 1.0)?;
        let ir = &self.ir;
        check_positive("ir.update_hz", ir.update_hz, 1000.0)?;
        check_positive("ir.range_m", ir.range_m, 2.0)?;
        check_positive("ir.height_m", ir.height_m, 2.0)?;
        check_range("ir.ray_spread_deg", ir.ray_spread_deg, 0.0, 89.0)?;
        check_range("ir.noise_sigma", ir.noise_sigma, 0.0, 1e4)?;
        check_range("ir.noise_relative", ir.noise_relative, 0.0, 1.0)?;
        check_positive("ir.max_value", ir.max_value, 1e6)?;
        if ir.sensors.len() != 7 {
            return Err(SpecError::invalid(
                "ir.sensors",
                format!("{} sensors: a Thymio II has 7", ir.sensors.len()),
            ));
        }
        for (i, sensor) in ir.sensors.iter().enumerate() {
            check_range(&format!("ir.sensors[{i}].x_m"), sensor.x_m, -1.0, 1.0)?;
            check_range(&format!("ir.sensors[{i}].y_m"), sensor.y_m, -1.0, 1.0)?;
            check_range(
                &format!("ir.sensors[{i}].heading_rad"),
                sensor.heading_rad,
                -std::f64::consts::TAU,
                std::f64::consts::TAU,
            )?;
        }
        match &ir.response {
            IrResponse::Enki { m, x0_cm, c_cm2 } => {
                check_positive("ir.response.m", *m, 1e6)?;
                check_range("ir.response.x0_cm", *x0_cm, 0.0, 10.0)?;
                check_positive("ir.response.c_cm2", *c_cm2, 1e6)?;
            }
            IrResponse::Table {
                distances_cm,
                values,
            } => {
                for d in distances_cm {
                    check_range("ir.response.distances_cm", *d, 0.0, 1e3)?;
                }
                for v in values {
                    check_range("ir.response.values", *v, 0.0, 1e6)?;
                }
                if distances_cm.len() < 2 || distances_cm.len() != values.len() {
                    return Err(SpecError::invalid(
                        "ir.response.distances_cm",
                        "expected at least 2 distances and as many values",
                    ));
                }
                if distances_cm
                    .windows(2)
                    .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
                {
                    return Err(SpecError::invalid(
                        "ir.response.distances_cm",
                        "distances must increase strictly",
                    ));
                }
            }
        }
        let c = &self.camera;
        check_range("camera.mount.x_m", c.mount.x_m, -1.0, 1.0)?;
        check_range("camera.mount.y_m", c.mount.y_m, -1.0, 1.0)?;
        check_range("camera.mount.height_m", c.mount.height_m, 0.0, 2.0)?;
        check_range("camera.mount.pitch_deg", c.mount.pitch_deg, -89.0, 89.0)?;
        if c.width_px == 0 || c.height_px == 0 {
            return Err(SpecError::invalid(
                "camera.width_px",
                "image size must be at least 1 x 1",
            ));
        }
        c.fisheye.validate("camera.fisheye")?;
        c.unwarped.validate("camera.unwarped")?;
        check_positive("camera.rate_hz", c.rate_hz, 1000.0)?;
        let d = &self.detector;
        check_range("detector.score_threshold", d.score_threshold, 0.0, 1.0)?;
        check_range(
            "detector.reach.max_range_m",
            d.reach.max_range_m,
            0.0,
            1000.0,
        )?;
        check_range("detector.reach.min_box_px", d.reach.min_box_px, 0.0, 1000.0)?;
        let e = &d.errors;
        check_range(
            "detector.errors.miss_probability",
            e.miss_probability,
            0.0,
            1.0,
        )?;
        check_range(
            "detector.errors.edge_miss_probability",
            e.edge_miss_probability,
            0.0,
            1.0,
        )?;
        check_range("detector.errors.min_width_px", e.min_width_px, 0.0, 1000.0)?;
        check_range(
            "detector.errors.reference_width_px",
            e.reference_width_px,
            e.min_width_px,
            1000.0,
        )?;
        check_range("detector.errors.jitter_px", e.jitter_px, 0.0, 100.0)?;
        check_range(
            "detector.errors.false_positives_per_frame",
            e.false_positives_per_frame,
            0.0,
            100.0,
        )?;
        check_range("detector.errors.score", e.score, 0.0, 1.0)?;
        Ok(())
    }

    /// Radius of the smallest circle around the body origin containing the footprint, m.
    pub fn bounding_radius(&self) -> f64 {
        self.body
            .footprint
            .iter()
            .map(|p| p[0].hypot(p[1]))
            .fold(0.0, f64::max)
    }
}
