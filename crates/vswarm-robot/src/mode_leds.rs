//! The top LEDs as the robots' code lights them: `leds.top` is a native function of the Thymio, not
//! a variable, so the onboard Python loads an AESL script through asebamedulla's `LoadScripts` that
//! calls it. Here the script is loaded once and handles an event carrying the colour; it also keeps
//! the colour in a variable, so that what the Thymio shows can be read back. The LEDs are on a path
//! that cannot stop the robot: a failure is said once and the robot drives on without them.

use std::io::Write;

use crate::aseba::AsebaLink;

/// The global event that sets the top LEDs (three arguments: red, green, blue, 0-32).
pub const LED_EVENT: &str = "vswarm_leds";

/// The script's variable holding the colour last shown.
pub const LED_SHOWN_VARIABLE: &str = "vswarm_leds_shown";

/// The AESL file that lights the top LEDs of node `node` on the event [`LED_EVENT`].
pub fn led_script(node: &str) -> String {
    let node = node
        .replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;");
    format!(
        "<!DOCTYPE aesl-source>\n<network>\n<event size=\"3\" name=\"{LED_EVENT}\"/>\n\
         <keywords flag=\"true\"/>\n<node nodeId=\"1\" name=\"{node}\">var {LED_SHOWN_VARIABLE}[3]\n\
         onevent {LED_EVENT}\n\t{LED_SHOWN_VARIABLE} = event.args[0:2]\n\
         \tcall leds.top(event.args[0], event.args[1], event.args[2])\n</node>\n</network>\n"
    )
}

/// The top LEDs of one Thymio: the colour shown, or why they are off.
pub struct ModeLeds {
    shown: Option<[i16; 3]>,
    working: bool,
}

impl ModeLeds {
    /// LEDs that stay off (`--no-leds`).
    pub fn off() -> Self {
        Self {
            shown: None,
            working: false,
        }
    }

    /// Loads the LED script into the node; on failure says why, once, and leaves the LEDs off.
    pub fn load(aseba: &AsebaLink) -> Self {
        match write_and_load(aseba) {
            Ok(()) => Self {
                shown: None,
                working: true,
            },
            Err(e) => {
                eprintln!("warning: the mode LEDs stay off: {e}");
                Self::off()
            }
        }
    }

    /// Shows `colour` if it is not shown already; on failure says why, once, and drives on.
    pub fn show(&mut self, aseba: &AsebaLink, colour: [i16; 3]) {
        if !self.working || self.shown == Some(colour) {
            return;
        }
        match aseba.send_event(LED_EVENT, &colour) {
            Ok(()) => self.shown = Some(colour),
            Err(e) => {
                eprintln!("warning: the mode LEDs stay off from now on: {e}");
                self.working = false;
            }
        }
    }
}

fn write_and_load(aseba: &AsebaLink) -> Result<(), String> {
    let mut file = tempfile::Builder::new()
        .prefix("vswarm-leds-")
        .suffix(".aesl")
        .tempfile()
        .map_err(|e| format!("writing the LED script: {e}"))?;
    file.write_all(led_script(aseba.node()).as_bytes())
        .and_then(|()| file.flush())
        .map_err(|e| format!("writing the LED script: {e}"))?;
    let path = file.path().to_string_lossy().into_owned();
    aseba.load_scripts(&path).map_err(|e| {
        // asebamedulla 1.6 aborts inside LoadScripts when the en_US.UTF-8 locale is missing.
        format!(
            "{e} (asebamedulla's LoadScripts needs the en_US.UTF-8 locale; or run with --no-leds)"
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_script_declares_the_event_and_calls_the_native_function() {
        let script = led_script("thymio-II");
        assert!(script.starts_with("<!DOCTYPE aesl-source>"));
        assert!(script.contains("<event size=\"3\" name=\"vswarm_leds\"/>"));
        assert!(script.contains("<node nodeId=\"1\" name=\"thymio-II\">"));
        assert!(script.contains("onevent vswarm_leds"));
        assert!(script.contains("call leds.top(event.args[0], event.args[1], event.args[2])"));
    }

    #[test]
    fn a_node_name_is_escaped_for_xml() {
        assert!(led_script("a\"<b").contains("name=\"a&quot;&lt;b\""));
    }
}
