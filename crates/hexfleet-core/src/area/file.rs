//! Area files (temporary stub).
