//! The physical world: reference path, kinematic single-track ego, controller, scripted
//! objects and oriented-box collision.
