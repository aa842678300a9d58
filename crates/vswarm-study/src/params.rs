//! Study parameters set on a run's configuration, by short name or by path into the robot model,
//! the controller or the run settings.
//!
//! Short names: `alpha0`, `beta0` (paper convention) and `N` for both models; `fov` and
//! `boundary` (`"torus"` or `"walls"`) for the idealised model; `virtual_fov` (rad) for the twin.
//! The embodiment ladder's options, each `true` or `false`: `robot_timing` and `robot_kinematics`
//! for the idealised model, `ideal_turning` for the twin.
//! Paths: `robot.<field>...` (the robot model, e.g. `robot.wheels.friction`,
//! `robot.motors.time_constant_s`, `robot.body.mass_kg`), `controller.<field>...` (the onboard
//! controller, e.g. `controller.sentinel.threshold`), `sim.<field>...` (run settings, e.g.
//! `sim.latency_s`, `sim.control_hz`) and `arena.<field>...` (the arena, e.g.
//! `arena.inner_wall.ir_reflectivity`) for the twin, and `abm.<field>...` for the idealised model.

use serde::Serialize;
use serde::de::DeserializeOwned;
use toml::Value;
use vswarm_abm::{AbmConfig, Boundary, RobotKinematics, RobotTiming};
use vswarm_sim::{IdealTurning, SimConfig};
use vswarm_spec::{Arena, Range, RobotModel};

use crate::study::value_text;

/// What one run is made from, before its seed is set.
#[derive(Clone, Debug, PartialEq)]
pub enum RunSetup {
    Abm(Box<AbmConfig>),
    Twin(Box<TwinSetup>),
}

/// A twin run's settings, robot model and arena.
#[derive(Clone, Debug, PartialEq)]
pub struct TwinSetup {
    pub sim: SimConfig,
    pub robot: RobotModel,
    pub arena: Arena,
}

const ABM_NAMES: &str =
    "alpha0, beta0, N, fov, boundary, robot_timing, robot_kinematics, turn_scale or abm.<field>";
const TWIN_NAMES: &str = "alpha0, beta0, N, virtual_fov, ideal_turning, robot.<field>, \
                          controller.<field>, sim.<field> or arena.<field>";

impl RunSetup {
    /// Sets parameter `name` to `value`; the error names the parameter, the value and what is
    /// allowed.
    pub fn set(&mut self, name: &str, value: &Value) -> Result<(), String> {
        let shown = value_text(value);
        let fail = |allowed: &str| Err(format!("parameter `{name}` = {shown}: {allowed}"));
        match self {
            RunSetup::Abm(config) => match name {
                "alpha0" => config.params.set_alpha0(number(name, value, Range::GAIN)?),
                "beta0" => config.params.bet0 = number(name, value, Range::GAIN)?,
                "N" => config.agents = count(name, value)?,
                "fov" => config.fov = number(name, value, Range::FRACTION)?,
                "boundary" => {
                    config.boundary = match value.as_str().map(str::parse::<Boundary>) {
                        Some(Ok(boundary)) => boundary,
                        Some(Err(e)) => return fail(&e),
                        None => return fail("expected a name: `torus` or `walls`"),
                    }
                }
                "robot_timing" => {
                    config.embodiment.timing = flag(name, value)?.then(RobotTiming::default)
                }
                "robot_kinematics" => {
                    config.embodiment.kinematics = flag(name, value)?.then(RobotKinematics::default)
                }
                "turn_scale" => {
                    config.embodiment.turn_scale = number(name, value, Range::POSITIVE)?
                }
                "ideal_turning" => {
                    return fail(&format!(
                        "a ladder option of the twin; the idealised model takes {ABM_NAMES}"
                    ));
                }
                _ => match name.strip_prefix("abm.") {
                    Some(path) => set_path(config, path, value).map_err(|e| at(name, &shown, e))?,
                    None => {
                        return fail(&format!(
                            "unknown parameter; the idealised model takes {ABM_NAMES}"
                        ));
                    }
                },
            },
            RunSetup::Twin(twin) => {
                let TwinSetup { sim, robot, arena } = &mut **twin;
                match name {
                    "alpha0" => sim
                        .controller
                        .vision
                        .set_alpha0(number(name, value, Range::GAIN)?),
                    "beta0" => sim.controller.vision.bet0 = number(name, value, Range::GAIN)?,
                    "N" => sim.robots = count(name, value)?,
                    "virtual_fov" => {
                        sim.controller.vpf.virtual_fov_rad = number(name, value, Range::POSITIVE)?
                    }
                    "ideal_turning" => sim.ideal_turning = ideal_turning(name, value)?,
                    "turn_scale" => {
                        return fail(
                            "the twin's turn-rate multiplier is a setting of ideal turning: \
                             ideal_turning = { turn_scale = K }",
                        );
                    }
                    "robot_timing" | "robot_kinematics" => {
                        return fail(&format!(
                            "a ladder option of the idealised model (the twin has the robots' \
                             timing and kinematics); the twin takes {TWIN_NAMES}"
                        ));
                    }
                    "fov" | "boundary" => {
                        return fail(&format!(
                            "a parameter of the idealised model; the twin takes {TWIN_NAMES}"
                        ));
                    }
                    _ => {
                        let result = if let Some(path) = name.strip_prefix("robot.") {
                            set_path(robot, path, value)
                        } else if let Some(path) = name.strip_prefix("controller.") {
                            set_path(&mut sim.controller, path, value)
                        } else if let Some(path) = name.strip_prefix("sim.") {
                            set_path(sim, path, value)
                        } else if let Some(path) = name.strip_prefix("arena.") {
                            set_path(arena, path, value)
                                .and_then(|()| arena.validate().map_err(|e| e.to_string()))
                        } else {
                            return fail(&format!(
                                "unknown parameter; the twin takes {TWIN_NAMES}"
                            ));
                        };
                        result.map_err(|e| at(name, &shown, e))?;
                    }
                }
            }
        }
        Ok(())
    }

    /// Sets the run's seed.
    pub fn set_seed(&mut self, seed: u64) {
        match self {
            RunSetup::Abm(config) => config.seed = seed,
            RunSetup::Twin(twin) => twin.sim.seed = seed,
        }
    }
}

fn at(name: &str, shown: &str, message: String) -> String {
    format!("parameter `{name}` = {shown}: {message}")
}

/// A parameter's number, checked by the shared rule.
fn number(name: &str, value: &Value, range: Range) -> Result<f64, String> {
    let shown = value_text(value);
    let x = value
        .as_float()
        .or_else(|| value.as_integer().map(|i| i as f64))
        .ok_or_else(|| format!("parameter `{name}` = {shown}: expected {range}"))?;
    range
        .check(x)
        .map_err(|e| format!("parameter `{name}`: {e}"))
}

/// Ideal turning from `true`/`false` or a table of its settings (`turn_scale`,
/// `proportional_to_speed`, `step_s`), checked.
fn ideal_turning(name: &str, value: &Value) -> Result<Option<IdealTurning>, String> {
    if let Some(on) = value.as_bool() {
        return Ok(on.then(IdealTurning::default));
    }
    let shown = value_text(value);
    let Value::Table(_) = value else {
        return Err(format!(
            "parameter `{name}` = {shown}: expected true, false or a table of its settings \
             (turn_scale, proportional_to_speed, step_s)"
        ));
    };
    let ideal: IdealTurning = value.clone().try_into().map_err(|e: toml::de::Error| {
        format!("parameter `{name}` = {shown}: {}", e.message().trim())
    })?;
    ideal
        .validate()
        .map_err(|e| format!("parameter `{name}` = {shown}: {e}"))?;
    Ok(Some(ideal))
}

fn flag(name: &str, value: &Value) -> Result<bool, String> {
    value.as_bool().ok_or_else(|| {
        format!(
            "parameter `{name}` = {}: expected true or false",
            value_text(value)
        )
    })
}

fn count(name: &str, value: &Value) -> Result<usize, String> {
    value
        .as_integer()
        .or_else(|| {
            value
                .as_float()
                .filter(|x| x.fract() == 0.0)
                .map(|x| x as i64)
        })
        .filter(|&n| n >= 1)
        .map(|n| n as usize)
        .ok_or_else(|| {
            format!(
                "parameter `{name}` = {}: expected a whole number, at least 1",
                value_text(value)
            )
        })
}

/// Sets the field at dotted `path` of `target` through its serialised form, so that every field
/// of the configuration types is reachable and checked by their own deserialisation.
fn set_path<T: Serialize + DeserializeOwned>(
    target: &mut T,
    path: &str,
    value: &Value,
) -> Result<(), String> {
    let mut tree = Value::try_from(&*target).map_err(|e| format!("cannot be set: {e}"))?;
    let keys: Vec<&str> = path.split('.').collect();
    let mut node = &mut tree;
    for (depth, key) in keys.iter().enumerate() {
        let Value::Table(table) = node else {
            return Err(format!("`{}` has no fields", keys[..depth].join(".")));
        };
        let last = depth + 1 == keys.len();
        if !table.contains_key(*key) {
            let known: Vec<&String> = table.keys().collect();
            // A missing last key may be an unset optional field: deserialisation decides.
            if !last {
                return Err(format!("no field `{key}`; fields here: {known:?}"));
            }
        }
        if last {
            let value = match (table.get(*key), value) {
                (Some(Value::Float(_)), Value::Integer(i)) => Value::Float(*i as f64),
                (Some(Value::Table(_)), _) => {
                    return Err(format!("`{path}` is a group of fields, not one value"));
                }
                _ => value.clone(),
            };
            table.insert((*key).to_string(), value);
            break;
        }
        node = table.get_mut(*key).expect("checked above");
    }
    *target = tree
        .try_into()
        .map_err(|e: toml::de::Error| e.message().trim().to_string())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn twin() -> RunSetup {
        let root = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
        RunSetup::Twin(Box::new(TwinSetup {
            sim: SimConfig::default(),
            robot: vswarm_spec::load_robot_model(&root.join("robot_models/thymio2.toml")).unwrap(),
            arena: vswarm_spec::load_arena(&root.join("arenas/vswarm_9x6.toml")).unwrap(),
        }))
    }

    #[test]
    fn paths_reach_robot_controller_and_run_fields() {
        let mut setup = twin();
        setup
            .set("robot.wheels.friction", &Value::Float(0.4))
            .unwrap();
        setup
            .set("robot.motors.time_constant_s", &Value::Integer(1))
            .unwrap();
        setup
            .set("controller.sentinel.threshold", &Value::Integer(9000))
            .unwrap();
        setup.set("sim.latency_s", &Value::Float(0.2)).unwrap();
        setup.set("sim.camera_hz", &Value::Float(3.0)).unwrap();
        setup.set("beta0", &Value::Float(2.5)).unwrap();
        setup.set("N", &Value::Integer(4)).unwrap();
        setup
            .set("arena.inner_wall.ir_reflectivity", &Value::Float(0.45))
            .unwrap();
        setup
            .set(
                "controller.avoidance.fix",
                &Value::String("step-forward".into()),
            )
            .unwrap();
        setup.set("sim.faults.after_s", &Value::Integer(8)).unwrap();
        let RunSetup::Twin(twin) = setup else {
            unreachable!()
        };
        let TwinSetup { sim, robot, arena } = *twin;
        assert_eq!(arena.inner_wall.unwrap().ir_reflectivity, 0.45);
        assert_eq!(
            sim.controller.avoidance.fix,
            vswarm_controller::avoidance::AvoidanceFix::StepForward
        );
        assert_eq!(sim.faults.after_s, 8.0);
        assert_eq!(robot.wheels.friction, 0.4);
        assert_eq!(robot.motors.time_constant_s, 1.0);
        assert_eq!(sim.controller.sentinel.threshold, 9000);
        assert_eq!(sim.latency_s, 0.2);
        assert_eq!(sim.camera_hz, Some(3.0));
        assert_eq!(sim.controller.vision.bet0, 2.5);
        assert_eq!(sim.robots, 4);
    }

    #[test]
    fn unknown_paths_and_wrong_values_are_named() {
        let cases = [
            (
                "robot.wheels.grip",
                Value::Float(0.4),
                "unknown field `grip`",
            ),
            (
                "robot.tyres.friction",
                Value::Float(0.4),
                "no field `tyres`",
            ),
            ("robot.wheels", Value::Float(0.4), "a group of fields"),
            ("sim.robots", Value::String("ten".into()), "invalid type"),
            ("wheel_friction", Value::Float(0.4), "unknown parameter"),
            (
                "fov",
                Value::Float(0.5),
                "a parameter of the idealised model",
            ),
            ("N", Value::Integer(0), "at least 1"),
            (
                "arena.inner_wall.ir_reflectivity",
                Value::Float(-0.5),
                "inner_wall.ir_reflectivity",
            ),
            (
                "controller.avoidance.fix",
                Value::String("reverse".into()),
                "unknown variant `reverse`",
            ),
        ];
        for (name, value, expected) in cases {
            let err = twin().set(name, &value).unwrap_err();
            assert!(
                err.starts_with(&format!("parameter `{name}` = ")) && err.contains(expected),
                "{name}: {err}"
            );
        }
        let mut abm = RunSetup::Abm(Box::default());
        abm.set("boundary", &Value::String("walls".into())).unwrap();
        abm.set("abm.radius", &Value::Float(6.0)).unwrap();
        let err = abm
            .set("boundary", &Value::String("box".into()))
            .unwrap_err();
        assert!(
            err.contains("`box` is not one of `torus`, `walls`"),
            "{err}"
        );
        let RunSetup::Abm(config) = abm else {
            unreachable!()
        };
        assert_eq!((config.boundary, config.radius), (Boundary::Walls, 6.0));
    }

    #[test]
    fn ladder_options_belong_to_their_model() {
        let mut abm = RunSetup::Abm(Box::default());
        abm.set("robot_timing", &Value::Boolean(true)).unwrap();
        abm.set("robot_kinematics", &Value::Boolean(true)).unwrap();
        let err = abm.set("ideal_turning", &Value::Boolean(true)).unwrap_err();
        assert!(err.contains("a ladder option of the twin"), "{err}");
        let err = abm.set("robot_timing", &Value::Integer(1)).unwrap_err();
        assert!(err.contains("expected true or false"), "{err}");
        let RunSetup::Abm(config) = abm else {
            unreachable!()
        };
        assert!(config.embodiment.timing.is_some() && config.embodiment.kinematics.is_some());
        let mut twin = twin();
        twin.set("ideal_turning", &Value::Boolean(true)).unwrap();
        for option in ["robot_timing", "robot_kinematics"] {
            let err = twin.set(option, &Value::Boolean(true)).unwrap_err();
            assert!(
                err.contains("a ladder option of the idealised model"),
                "{err}"
            );
        }
        let RunSetup::Twin(twin) = twin else {
            unreachable!()
        };
        assert_eq!(twin.sim.ideal_turning, Some(IdealTurning::default()));
    }

    /// The dose-response study's multiplier: a number > 0 in the idealised model, a setting of
    /// ideal turning in the twin; 0, negatives and unknown settings are refused by name.
    #[test]
    fn the_turn_rate_multiplier_is_set_and_checked_in_both_models() {
        let mut abm = RunSetup::Abm(Box::default());
        abm.set("turn_scale", &Value::Float(0.25)).unwrap();
        for bad in [Value::Float(0.0), Value::Float(-1.0)] {
            let err = abm.set("turn_scale", &bad).unwrap_err();
            assert!(err.starts_with("parameter `turn_scale`"), "{err}");
        }
        let RunSetup::Abm(config) = abm else {
            unreachable!()
        };
        assert_eq!(config.embodiment.turn_scale, 0.25);
        let mut twin = twin();
        let table = |text: &str| -> Value { toml::from_str::<toml::Table>(text).unwrap().into() };
        twin.set(
            "ideal_turning",
            &table("turn_scale = 0.0588\nproportional_to_speed = true"),
        )
        .unwrap();
        let err = twin.set("turn_scale", &Value::Float(0.25)).unwrap_err();
        assert!(err.contains("ideal_turning = { turn_scale = K }"), "{err}");
        for (text, needle) in [
            ("turn_scale = 0", "ideal_turning.turn_scale"),
            ("turn_scale = -2", "ideal_turning.turn_scale"),
            ("turn_rate = 1", "unknown field `turn_rate`"),
        ] {
            let err = twin.set("ideal_turning", &table(text)).unwrap_err();
            assert!(
                err.starts_with("parameter `ideal_turning`") && err.contains(needle),
                "{text}: {err}"
            );
        }
        let RunSetup::Twin(twin) = twin else {
            unreachable!()
        };
        let ideal = twin.sim.ideal_turning.unwrap();
        assert_eq!(
            (ideal.turn_scale, ideal.proportional_to_speed),
            (0.0588, true)
        );
    }
}
