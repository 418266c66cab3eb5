"""Dynamic models: inverse and forward dynamics, mass matrix, friction, external forces."""
