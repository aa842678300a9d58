//! Why a run cannot be set up.

vswarm_spec::message_error! {
    /// A run that cannot be set up (a rate, a placement, a setting), with the reason.
    pub struct SetupError;
}
