//! Curve-radius guidance (issue 6). Pure: computes on the engine, no IO.
