"""swarmnav: local distributed navigation control for robot swarms."""
