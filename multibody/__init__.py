"""exudyn multibody simulation of the spinning flexible body."""
