//! From a goal layout to ordered pick-and-place actions.
