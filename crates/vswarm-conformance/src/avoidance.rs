//! IR sentinel, avoidance routine and wheels over time, through the robot binary's onboard
//! pipeline: the samples and frames merged in time order, each frame stepped with the latest
//! sample's reading.

use std::collections::BTreeMap;

use vswarm_controller::avoidance::Manoeuvre;
use vswarm_controller::sentinel::Trigger;
use vswarm_controller::{CommandFate, Mode, StepOutput};
use vswarm_robot::{CameraFrame, Onboard, Sensed};

use crate::cases::{AvoidanceCase, StepRun, controller_config};
use crate::compare::close;
use crate::report::CaseOutcome;

/// One input of the merged stream.
enum Input {
    Sample(usize),
    Frame(usize),
}

/// The state after a step as the file names it: wheel command and activity.
#[derive(Clone, Debug, PartialEq)]
struct State {
    wheels: Option<[f64; 2]>,
    activity: String,
}

fn manoeuvre_name(m: Manoeuvre) -> &'static str {
    match m {
        Manoeuvre::BackStop => "BackStop",
        Manoeuvre::BlindTurnRight => "BlindTurnRight",
        Manoeuvre::TurnRight => "TurnRight",
        Manoeuvre::TurnLeft => "TurnLeft",
        Manoeuvre::Forward => "Forward",
    }
}

fn state_of(step: &StepOutput) -> State {
    let activity = match (step.mode, step.command) {
        (Mode::Avoiding(m), _) => manoeuvre_name(m).to_string(),
        (Mode::Holding(_), _) => "hold".to_string(),
        (Mode::Vision, None) => "none".to_string(),
        (Mode::Vision, Some(_)) => "vision".to_string(),
    };
    State {
        wheels: step.command,
        activity,
    }
}

/// The expected state of every step, from the run-length coding.
fn expand(runs: &[StepRun], steps: usize) -> Result<Vec<State>, String> {
    let mut states = Vec::with_capacity(steps);
    for (k, run) in runs.iter().enumerate() {
        let end = runs.get(k + 1).map_or(steps, |next| next.0);
        if run.0 != states.len() || end < run.0 || end > steps {
            return Err(format!(
                "steps entry {k} starts at {}, expected {}",
                run.0,
                states.len()
            ));
        }
        let wheels = match (run.1, run.2) {
            (Some(l), Some(r)) => Some([l, r]),
            _ => None,
        };
        for _ in run.0..end {
            states.push(State {
                wheels,
                activity: run.3.clone(),
            });
        }
    }
    if states.len() != steps {
        return Err(format!("steps cover {} inputs of {steps}", states.len()));
    }
    Ok(states)
}

fn same_state(want: &State, got: &State) -> bool {
    let wheels = match (want.wheels, got.wheels) {
        (None, None) => true,
        (Some(w), Some(g)) if want.activity == "vision" => close(w[0], g[0]) && close(w[1], g[1]),
        (Some(w), Some(g)) => w == g,
        _ => false,
    };
    wheels && want.activity == got.activity
}

/// Runs one case of `avoidance.jsonl`.
pub fn check(case: &AvoidanceCase) -> Result<CaseOutcome, String> {
    let config = controller_config(&case.params, &BTreeMap::new())?;
    let mut onboard = Onboard::new(config, None, None);
    let mut inputs: Vec<(i64, Input)> = (0..case.samples.len())
        .map(|k| (k as i64 * case.sample_period_us, Input::Sample(k)))
        .chain(
            case.frames
                .iter()
                .enumerate()
                .map(|(j, f)| (f.t_us, Input::Frame(j))),
        )
        .collect();
    inputs.sort_by_key(|(t, _)| *t);

    let mut outcome = CaseOutcome::new(format!("scenario {}", case.scenario));
    let expected_states = expand(&case.expect.steps, inputs.len())?;
    let mut sentinel = String::new();
    let mut commands: Vec<Option<(f64, f64, &'static str)>> = vec![None; case.frames.len()];
    let mut queued: Vec<usize> = Vec::new();
    let mut sequence: Vec<&'static str> = Vec::new();
    let mut last = None;
    let mut prox = [0; 7];
    for (index, (t_us, input)) in inputs.iter().enumerate() {
        let time = *t_us as f64 / 1e6;
        let camera = match input {
            Input::Sample(k) => {
                prox = case.samples[*k];
                None
            }
            Input::Frame(j) => Some(CameraFrame::Detections(
                case.frames[*j].output.detections()?,
            )),
        };
        let (step, _, _) = onboard.step(Sensed { time, prox, camera })?;
        let d = step.diagnostics;
        if let Input::Sample(k) = input {
            if !d.sampled {
                outcome.fail("schedule", || {
                    format!("sample {k} at {t_us} us was not taken")
                });
            }
            sentinel.push(match d.trigger {
                Some(Trigger::Front(_)) => 'F',
                Some(Trigger::Back(_)) => 'B',
                None => '0',
            });
        }
        if !step.mode.is_avoiding() {
            for j in queued.drain(..) {
                if let Some(c) = commands[j].as_mut() {
                    c.2 = "dropped";
                }
            }
        }
        if let (Input::Frame(j), Some(fate)) = (input, d.fate) {
            let name = match fate {
                CommandFate::Wheels => "wheels",
                CommandFate::Avoid => "avoid",
                CommandFate::Queued => {
                    queued.push(*j);
                    "unread"
                }
            };
            commands[*j] = Some((d.vision.v, d.vision.dpsi, name));
        }
        if let Some(m) = d.started {
            sequence.push(manoeuvre_name(m));
        }
        let got = state_of(&step);
        let want = &expected_states[index];
        if !same_state(want, &got) {
            outcome.fail("steps", || {
                format!("step {index} at {t_us} us (prox {prox:?}): expected {want:?}, got {got:?}")
            });
        }
        last = Some(step);
    }
    // The script ends: a stop still under way busy-waits to its end and drops what queued.
    let stopping = last.is_some_and(|s| s.mode == Mode::Avoiding(Manoeuvre::BackStop));
    if stopping {
        for j in queued.drain(..) {
            if let Some(c) = commands[j].as_mut() {
                c.2 = "dropped";
            }
        }
    }
    let end = match last.map(|s| s.mode) {
        Some(Mode::Avoiding(m)) if m != Manoeuvre::BackStop => "emergency",
        _ => "control",
    };

    if sentinel != case.expect.sentinel {
        let at = first_difference(sentinel.as_bytes(), case.expect.sentinel.as_bytes());
        outcome.fail("sentinel", || {
            format!(
                "first differs at sample {at} (prox {:?}): expected {}, got {sentinel}",
                case.samples.get(at),
                case.expect.sentinel
            )
        });
    }
    if case.expect.commands.len() != commands.len() {
        return Err(format!(
            "{} frames but {} commands",
            commands.len(),
            case.expect.commands.len()
        ));
    }
    for (j, (want, got)) in case.expect.commands.iter().zip(&commands).enumerate() {
        let agrees = match (want, got) {
            (None, None) => true,
            (Some(w), Some(g)) => close(w.0, g.0) && close(w.1, g.1) && w.2 == g.2,
            _ => false,
        };
        if !agrees {
            outcome.fail("commands", || {
                format!(
                    "frame {j} at {} us: expected {want:?}, got {got:?}",
                    case.frames[j].t_us
                )
            });
        }
    }
    if sequence != case.expect.sequence {
        outcome.fail("sequence", || {
            format!("expected {:?}, got {sequence:?}", case.expect.sequence)
        });
    }
    if end != case.expect.end.queue {
        outcome.fail("end", || {
            format!(
                "expected the script to end waiting on {}, got {end}",
                case.expect.end.queue
            )
        });
    }
    Ok(outcome)
}

fn first_difference(a: &[u8], b: &[u8]) -> usize {
    a.iter()
        .zip(b)
        .position(|(x, y)| x != y)
        .unwrap_or(a.len().min(b.len()))
}

/// Found missing by cargo-mutants (docs/testing.md): the run-length coding's checks, the
/// tolerance kept to vision commands alone, and where a sentinel first differs.
#[cfg(test)]
mod tests {
    use super::*;

    fn run(start: usize, activity: &str) -> StepRun {
        StepRun(start, Some(1.0), Some(-1.0), activity.to_string())
    }

    #[test]
    fn the_steps_coding_must_cover_every_input_in_order() {
        let states = expand(&[run(0, "vision"), run(2, "Forward"), run(2, "hold")], 4).unwrap();
        let activities: Vec<&str> = states.iter().map(|s| s.activity.as_str()).collect();
        // A run that ends where it starts is empty.
        assert_eq!(activities, ["vision", "vision", "hold", "hold"]);
        assert_eq!(states[0].wheels, Some([1.0, -1.0]));
        let refused = |runs: &[StepRun], steps: usize| expand(runs, steps).unwrap_err();
        // Not starting at the first input, or leaving a gap.
        assert!(refused(&[run(1, "vision")], 3).contains("starts at 1, expected 0"));
        // Going back: the second run ends before it starts.
        let back = refused(&[run(0, "vision"), run(3, "hold"), run(1, "hold")], 5);
        assert!(back.contains("entry 1 starts at 3"), "{back}");
        // Running past the inputs.
        assert!(refused(&[run(0, "vision"), run(6, "hold")], 5).contains("entry 0 starts at 0"));
        // Falling short of them.
        let short = refused(&[], 2);
        assert!(short.contains("steps cover 0 inputs of 2"), "{short}");
    }

    #[test]
    fn only_vision_commands_are_compared_within_the_tolerance() {
        let state = |wheels: [f64; 2], activity: &str| State {
            wheels: Some(wheels),
            activity: activity.to_string(),
        };
        let nearly = [100.0 + 1e-10, -50.0];
        assert!(same_state(
            &state([100.0, -50.0], "vision"),
            &state(nearly, "vision")
        ));
        assert!(!same_state(
            &state([100.0, -50.0], "Forward"),
            &state(nearly, "Forward")
        ));
        assert!(same_state(
            &state([100.0, -50.0], "Forward"),
            &state([100.0, -50.0], "Forward")
        ));
        assert!(!same_state(
            &state([100.0, -50.0], "Forward"),
            &state([100.0, -50.0], "hold")
        ));
    }

    #[test]
    fn the_first_difference_is_the_first_unequal_sample_or_the_shorter_end() {
        assert_eq!(first_difference(b"0012F0", b"0012A0"), 4);
        assert_eq!(first_difference(b"F0", b"00"), 0);
        assert_eq!(first_difference(b"001", b"00123"), 3);
    }
}
