"""Lower controllers and action execution (seed 001): visual servoing, Algorithm 2, the skill FSM."""
