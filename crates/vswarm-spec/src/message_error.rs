//! The crates' error types that carry one message (which names the file, key or value at fault),
//! declared alike by [`message_error!`].

/// Declares `pub struct NAME(pub String)` with `Display` (the message), `Error` and
/// `From<String>`.
///
/// ```
/// vswarm_spec::message_error! {
///     /// A fleet that could not be started.
///     pub struct FleetError;
/// }
/// let e: FleetError = String::from("robot 3 did not connect").into();
/// assert_eq!(e.to_string(), "robot 3 did not connect");
/// ```
#[macro_export]
macro_rules! message_error {
    ($(#[$meta:meta])* $vis:vis struct $name:ident;) => {
        $(#[$meta])*
        #[derive(Clone, Debug, PartialEq)]
        $vis struct $name(pub String);

        impl ::std::fmt::Display for $name {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(&self.0)
            }
        }

        impl ::std::error::Error for $name {}

        impl From<String> for $name {
            fn from(message: String) -> Self {
                $name(message)
            }
        }
    };
}
