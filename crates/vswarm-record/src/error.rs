//! Why a recording cannot be written or read.

vswarm_spec::message_error! {
    /// A recording that cannot be written, or a file that is not a readable recording of this
    /// project.
    pub struct RecordError;
}
