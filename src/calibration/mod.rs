//! Calibration: finding the missing effect (issue 7). Pure: no IO.
