pub use crate::codec::*;
