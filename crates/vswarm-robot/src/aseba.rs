//! One Thymio node on the Aseba network, through asebamedulla's D-Bus interface: variables read and
//! set by name (`prox.horizontal`, `motor.left.target`), scripts loaded from an AESL file and
//! events sent by name. Errors say which of bus, medulla and node is missing.

use vswarm_controller::{PROX_COUNT, Prox};
use zbus::blocking::{Connection, Proxy};

use crate::error::HardwareError;

/// The Aseba network's D-Bus names.
const ASEBA_SERVICE: &str = "ch.epfl.mobots.Aseba";
const ASEBA_PATH: &str = "/";
const ASEBA_INTERFACE: &str = "ch.epfl.mobots.AsebaNetwork";

/// D-Bus errors that mean asebamedulla is not (or no longer) on the bus.
const SERVICE_GONE: [&str; 3] = [
    "org.freedesktop.DBus.Error.ServiceUnknown",
    "org.freedesktop.DBus.Error.NameHasNoOwner",
    "org.freedesktop.DBus.Error.NoReply",
];

/// One Thymio node on the Aseba network.
pub struct AsebaLink {
    proxy: Proxy<'static>,
    node: String,
    bus: String,
}

impl AsebaLink {
    /// Connects to the bus at `address` (the session bus when `None`) and checks that asebamedulla
    /// serves there and lists node `node`.
    pub fn connect(address: Option<&str>, node: &str) -> Result<Self, HardwareError> {
        let bus = address.map_or_else(
            || match std::env::var("DBUS_SESSION_BUS_ADDRESS") {
                Ok(a) => format!("the session bus ({a})"),
                Err(_) => "the session bus (DBUS_SESSION_BUS_ADDRESS is not set)".to_string(),
            },
            |a| format!("the bus at {a}"),
        );
        let cannot = |e: zbus::Error| HardwareError(format!("D-Bus: cannot connect to {bus}: {e}"));
        let connection = match address {
            Some(a) => zbus::blocking::connection::Builder::address(a)
                .map_err(cannot)?
                .build()
                .map_err(cannot)?,
            None => Connection::session().map_err(cannot)?,
        };
        let proxy = Proxy::new(&connection, ASEBA_SERVICE, ASEBA_PATH, ASEBA_INTERFACE)
            .map_err(|e| HardwareError(format!("D-Bus on {bus}: {e}")))?;
        let link = Self {
            proxy,
            node: node.into(),
            bus,
        };
        let nodes: Vec<String> = link
            .proxy
            .call("GetNodesList", &())
            .map_err(|e| link.failed("listing the Aseba nodes", e))?;
        if !nodes.iter().any(|n| n == node) {
            return Err(HardwareError(format!(
                "node {node} is not on the Aseba network (asebamedulla on {} lists {}); \
                 choose one with --thymio-node",
                link.bus,
                if nodes.is_empty() {
                    "no node".to_string()
                } else {
                    nodes.join(", ")
                }
            )));
        }
        Ok(link)
    }

    /// The error of a failed call: medulla gone is said as such, anything else with medulla's
    /// own message.
    fn failed(&self, doing: &str, e: zbus::Error) -> HardwareError {
        if let zbus::Error::MethodError(name, _, _) = &e
            && SERVICE_GONE.contains(&name.as_str())
        {
            return HardwareError(format!(
                "{doing}: asebamedulla is not on {} ({}): start it, or give its bus with \
                 --dbus-address",
                self.bus,
                name.as_str()
            ));
        }
        HardwareError(format!("{doing}: {e}"))
    }

    /// The node's name.
    pub fn node(&self) -> &str {
        &self.node
    }

    /// An Aseba variable's values.
    pub fn get(&self, variable: &str) -> Result<Vec<i16>, HardwareError> {
        self.proxy
            .call("GetVariable", &(self.node.as_str(), variable))
            .map_err(|e| self.failed(&format!("reading {variable} of {}", self.node), e))
    }

    /// Sets an Aseba variable.
    pub fn set(&self, variable: &str, values: &[i16]) -> Result<(), HardwareError> {
        self.proxy
            .call::<_, _, ()>("SetVariable", &(self.node.as_str(), variable, values))
            .map_err(|e| self.failed(&format!("setting {variable} of {}", self.node), e))
    }

    /// Loads the AESL file at `path` (read by asebamedulla, so a path on its machine) into the
    /// nodes it names.
    pub fn load_scripts(&self, path: &str) -> Result<(), HardwareError> {
        self.proxy
            .call::<_, _, ()>("LoadScripts", &(path,))
            .map_err(|e| self.failed(&format!("loading the script {path}"), e))
    }

    /// Sends the global event `name` (declared by a loaded script) with its arguments.
    pub fn send_event(&self, name: &str, args: &[i16]) -> Result<(), HardwareError> {
        self.proxy
            .call::<_, _, ()>("SendEventName", &(name, args))
            .map_err(|e| self.failed(&format!("sending the event {name}"), e))
    }

    /// The seven horizontal prox values.
    pub fn prox(&self) -> Result<Prox, HardwareError> {
        let values = self.get("prox.horizontal")?;
        if values.len() < PROX_COUNT {
            return Err(HardwareError(format!(
                "prox.horizontal of {} has {} values: expected {PROX_COUNT}",
                self.node,
                values.len()
            )));
        }
        let mut prox = [0; PROX_COUNT];
        for (p, v) in prox.iter_mut().zip(values) {
            *p = v as i32;
        }
        Ok(prox)
    }

    /// Sets both motor targets (Thymio units, kept within what the variable holds).
    pub fn set_motors(&self, left: i32, right: i32) -> Result<(), HardwareError> {
        let unit = |v: i32| v.clamp(i16::MIN as i32, i16::MAX as i32) as i16;
        self.set("motor.left.target", &[unit(left)])?;
        self.set("motor.right.target", &[unit(right)])
    }
}
