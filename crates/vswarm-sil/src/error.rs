//! Why a fleet of robot processes cannot be run.

vswarm_spec::message_error! {
    /// A fleet that could not be started.
    pub struct FleetError;
}
