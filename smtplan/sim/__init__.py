"""The simulated hospital: a pymunk world with the robot, Tom and John."""
