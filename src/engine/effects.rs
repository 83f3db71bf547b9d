//! (module owned by the growth-loop issue)
