//! (module owned by its issue; see ARCHITECTURE.md)
