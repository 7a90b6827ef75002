//! Tests of the robot stage.
