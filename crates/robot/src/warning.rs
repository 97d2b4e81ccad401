//! What a description does that Foresight accepts, as Pinocchio does, but a user should hear
//! about. The library prints nothing: a [`crate::Model`] keeps its warnings
//! ([`crate::Model::warnings`]) and the caller decides how to show them.

/// One thing worth a look in a robot description that still loaded.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LoadWarning {
    /// A link's inertia tensor is positive semi-definite (within rounding) but no rigid body
    /// could have it, as with the vendor placeholders `mass 1e-8, all six entries 1e-8`
    /// (principal moments 0, 0, 3e-8 kg m²). It is used as given, as Pinocchio uses it.
    #[error("inertia of link `{link}` (moved by joint `{joint}`) is not physically plausible: {reason}; used as given, as Pinocchio does")]
    ImplausibleInertia {
        link: String,
        /// The joint whose body the link is merged into.
        joint: String,
        reason: String,
    },
}
