//! The `with_*` setters of the options structs. Every options struct is
//! `#[non_exhaustive]`, so that a new field is not a breaking change; code outside the
//! crate starts from `Default` (or a named constructor) and sets fields with these.

/// Writes `pub fn $setter(self, value) -> Self` for each `$setter => $field: $type` of an
/// options struct, documented with a link to the field (whose docs give its meaning and
/// unit).
macro_rules! setters {
    ($ty:ident { $($(#[$attr:meta])* $setter:ident => $field:ident: $fty:ty),+ $(,)? }) => {
        impl $ty {
            $(
                $(#[$attr])*
                #[doc = concat!("The options with [`", stringify!($ty), "::", stringify!($field), "`] set to `value`.")]
                #[must_use]
                pub fn $setter(mut self, value: $fty) -> Self {
                    self.$field = value;
                    self
                }
            )+
        }
    };
}

pub(crate) use setters;
