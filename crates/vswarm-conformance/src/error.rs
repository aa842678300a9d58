//! Why a conformance run cannot start.

vswarm_spec::message_error! {
    /// A conformance directory or file that cannot be read as the format describes.
    pub struct InputError;
}
