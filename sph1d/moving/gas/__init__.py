"""Gas dynamics on moving particles: equations of state, forces, problems and exact solutions."""
