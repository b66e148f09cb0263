//! One spelling per name: an enum whose variants each carry the one string that `name()`,
//! serde and every message use, so the reports, the command line and the prose cannot
//! disagree.

/// Declares an enum with one name per variant (`Variant = "name"`), its `name()`,
/// `from_name()` and `NAMES`, and serde as those names (an unknown one lists them all).
macro_rules! spelled {
    (
        $(#[$meta:meta])*
        $vis:vis enum $enum:ident {
            $($(#[$variant_meta:meta])* $variant:ident = $text:literal),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        $vis enum $enum {
            $($(#[$variant_meta])* $variant),+
        }

        impl $enum {
            /// Every variant's name, in declaration order.
            pub const NAMES: &'static [&'static str] = &[$($text),+];

            /// Its one spelling: in the reports, on the command line and in prose.
            pub fn name(self) -> &'static str {
                match self {
                    $($enum::$variant => $text),+
                }
            }

            /// The variant spelled `text`, if one is.
            pub fn from_name(text: &str) -> Option<Self> {
                match text {
                    $($text => Some($enum::$variant),)+
                    _ => None,
                }
            }
        }

        impl serde::Serialize for $enum {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                serializer.serialize_str(self.name())
            }
        }

        impl<'de> serde::Deserialize<'de> for $enum {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                let text = String::deserialize(deserializer)?;
                Self::from_name(&text).ok_or_else(|| serde::de::Error::unknown_variant(&text, Self::NAMES))
            }
        }
    };
}

pub(crate) use spelled;
