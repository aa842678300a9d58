//! Why a dataset cannot be made or read.

vswarm_spec::message_error! {
    /// A dataset spec, directory or file that cannot be used; the message names the file, the key
    /// and what is allowed.
    pub struct DatasetError;
}
