//! One text form for each choice (a vision source, a boundary, a compression, ...): the same
//! name on the command line, in study and description files, in JSON and in a recording's
//! metadata. [`named_enum!`] declares the enum in the crate that owns it with its names and
//! their help; [`Named`] is what the command line and the readers use.

/// An enum whose every variant has one name.
pub trait Named: Sized + Copy + PartialEq + 'static {
    /// Every variant, in declaration order.
    const ALL: &'static [Self];
    /// Each variant's name, in the same order.
    const NAMES: &'static [&'static str];
    /// Each variant's one-line help, in the same order.
    const HELP: &'static [&'static str];
    /// Earlier names still read, with what they mean now.
    const OLD_NAMES: &'static [(&'static str, &'static str)];

    /// This variant's name.
    fn name(self) -> &'static str {
        let index = Self::ALL
            .iter()
            .position(|v| *v == self)
            .unwrap_or_default();
        Self::NAMES[index]
    }

    /// The variant called `name` (or by one of its old names); else a message listing the
    /// names.
    fn from_name(name: &str) -> Result<Self, String> {
        let name = Self::OLD_NAMES
            .iter()
            .find(|(old, _)| *old == name)
            .map_or(name, |(_, new)| new);
        Self::NAMES
            .iter()
            .position(|n| *n == name)
            .map(|i| Self::ALL[i])
            .ok_or_else(|| {
                format!(
                    "`{name}` is not one of {}",
                    Self::NAMES
                        .iter()
                        .map(|n| format!("`{n}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })
    }
}

/// Declares an enum with a name for each variant, and its `Named`, `Display`, `FromStr`,
/// `Serialize` and `Deserialize` through those names; `old names` are still read, and `default`
/// names the `Default` variant.
///
/// ```
/// vswarm_spec::named_enum! {
///     /// How a recording's chunks are compressed.
///     pub enum Packing {
///         /// Uncompressed.
///         Plain = "none",
///         /// LZ4.
///         Lz4 = "lz4",
///     }
///     old names { "uncompressed" => "none" }
///     default Lz4
/// }
/// assert_eq!("lz4".parse::<Packing>(), Ok(Packing::Lz4));
/// assert_eq!(Packing::Plain.to_string(), "none");
/// assert_eq!(Packing::default(), Packing::Lz4);
/// ```
#[macro_export]
macro_rules! named_enum {
    (
        $(#[$meta:meta])*
        $vis:vis enum $enum:ident {
            $(
                $(#[doc = $doc:literal])*
                $variant:ident = $name:literal
            ),+ $(,)?
        }
        $(old names { $($old:literal => $new:literal),* $(,)? })?
        $(default $default:ident)?
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        $vis enum $enum {
            $(
                $(#[doc = $doc])*
                $variant
            ),+
        }

        impl $crate::Named for $enum {
            const ALL: &'static [Self] = &[$($enum::$variant),+];
            const NAMES: &'static [&'static str] = &[$($name),+];
            const HELP: &'static [&'static str] = &[$(concat!($($doc),*).trim_ascii()),+];
            const OLD_NAMES: &'static [(&'static str, &'static str)] = &[$($(($old, $new)),*)?];
        }

        $(
            impl Default for $enum {
                fn default() -> Self {
                    $enum::$default
                }
            }
        )?

        impl $enum {
            /// Every variant, in declaration order.
            pub const ALL: &'static [Self] = <Self as $crate::Named>::ALL;

            /// This variant's one name.
            pub fn name(self) -> &'static str {
                <Self as $crate::Named>::name(self)
            }
        }

        impl ::std::fmt::Display for $enum {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str($crate::Named::name(*self))
            }
        }

        impl ::std::str::FromStr for $enum {
            type Err = String;

            fn from_str(text: &str) -> Result<Self, String> {
                <$enum as $crate::Named>::from_name(text)
            }
        }

        impl $crate::__serde::Serialize for $enum {
            fn serialize<S: $crate::__serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str($crate::Named::name(*self))
            }
        }

        impl<'de> $crate::__serde::Deserialize<'de> for $enum {
            fn deserialize<D: $crate::__serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let text = <String as $crate::__serde::Deserialize>::deserialize(d)?;
                <$enum as $crate::Named>::from_name(&text)
                    .map_err(<D::Error as $crate::__serde::de::Error>::custom)
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::Named;

    crate::named_enum! {
        /// A choice for the tests.
        enum Choice {
            /// The first
            /// of two.
            First = "first",
            /// The second.
            Second = "second+more",
        }
        old names { "second-more" => "second+more" }
    }

    #[test]
    fn names_read_back_and_old_names_still_read() {
        for &c in Choice::ALL {
            assert_eq!(c.to_string().parse::<Choice>(), Ok(c));
        }
        assert_eq!("second-more".parse::<Choice>(), Ok(Choice::Second));
        assert_eq!(Choice::Second.name(), "second+more");
        assert_eq!(
            "third".parse::<Choice>().unwrap_err(),
            "`third` is not one of `first`, `second+more`"
        );
        assert_eq!(Choice::HELP, ["The first of two.", "The second."]);
    }

    #[test]
    fn serde_uses_the_same_names() {
        #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
        struct Holder {
            choice: Choice,
        }
        let text = toml::to_string(&Holder {
            choice: Choice::Second,
        })
        .unwrap();
        assert_eq!(text.trim(), "choice = \"second+more\"");
        let back: Holder = toml::from_str("choice = \"second-more\"").unwrap();
        assert_eq!(back.choice, Choice::Second);
        assert!(toml::from_str::<Holder>("choice = \"x\"").is_err());
    }
}
