//! Code tables: the enums that recordings, summaries and the viewer protocol store as one byte
//! (intentions, behavior routines, motor controllers, courtship stages) are declared once with
//! [`code_enum!`](crate::code_enum), which gives each its codes, names and conversions from one list.

/// Declares a `#[repr(u8)]` enum whose variants carry explicit codes (0, 1, 2, … in order)
/// and names, with `NAMES` (by code), `code()`, `name()` and `from_code()`.
///
/// ```
/// shoal::code_enum! {
///     /// Traffic lights.
///     #[derive(Debug, Clone, Copy, PartialEq, Eq)]
///     pub enum Light {
///         /// Stop.
///         Red = 0 => "red",
///         /// Go.
///         Green = 1 => "green",
///     }
/// }
/// assert_eq!(Light::NAMES, ["red", "green"]);
/// assert_eq!(Light::from_code(1), Some(Light::Green));
/// assert_eq!(Light::Red.name(), "red");
/// assert_eq!(Light::from_code(2), None);
/// ```
#[macro_export]
macro_rules! code_enum {
    (
        $(#[$m:meta])*
        $vis:vis enum $name:ident {
            $( $(#[$vm:meta])* $variant:ident = $code:literal => $label:literal ),+ $(,)?
        }
    ) => {
        $(#[$m])*
        #[repr(u8)]
        $vis enum $name {
            $( $(#[$vm])* $variant = $code ),+
        }

        impl $name {
            /// The names of the codes, indexed by code.
            pub const NAMES: [&'static str; [$($label),+].len()] = [$($label),+];

            /// The code stored in recordings and messages.
            pub fn code(self) -> u8 {
                self as u8
            }

            /// The code's name, as recordings' headers list it.
            pub fn name(self) -> &'static str {
                Self::NAMES[self as usize]
            }

            /// The variant of `code`, or `None` for a code out of the table.
            pub fn from_code(code: u8) -> Option<Self> {
                match code {
                    $( $code => Some(Self::$variant), )+
                    _ => None,
                }
            }
        }

        // The codes run 0, 1, 2, … in declaration order, so `NAMES` is indexed by code.
        const _: () = {
            let codes = [$($code),+];
            let mut i = 0;
            while i < codes.len() {
                assert!(codes[i] == i as u8, "codes must run 0, 1, 2, … in order");
                i += 1;
            }
        };
    };
}
