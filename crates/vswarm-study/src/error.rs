//! Why a study cannot be used.

vswarm_spec::message_error! {
    /// A study file that cannot be used; the message names the file, the key and what is allowed.
    pub struct StudyError;
}
