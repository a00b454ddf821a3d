"""``ttbot replay``: videos of a logged run, the MuJoCo scene or a simulated camera's view, with
what the robot perceived, predicted and decided drawn over it (video.py is the entry point)."""
