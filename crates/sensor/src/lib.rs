//! The perception side: the phantom-injecting detector, the existence filter and tracker,
//! and the prediction of tracks into the planner's object list.
