//! Assembly (paper section 4): steps from the sequence, insertion domains
//! per contact, and the insertion vector of each step.

pub mod steps;
