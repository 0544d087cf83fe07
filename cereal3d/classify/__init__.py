"""Grain classification from the 25 grain traits: filled/unfilled, indica/japonica and variety, by
six models under two presets (the paper's settings, and grid search inside each training fold),
validated by stratified 10-fold cross-validation grouped by scan."""
