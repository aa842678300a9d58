//! Why the robot program stops.

vswarm_spec::message_error! {
    /// A hardware failure or the link's end.
    pub struct HardwareError;
}
