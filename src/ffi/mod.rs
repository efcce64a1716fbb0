//! The C boundary: only this module knows about C. Entry points check pointers, convert the
//! desc into Settings and call the core.
pub mod api;
pub(crate) mod boundary;
pub mod desc;
pub mod serialize;
