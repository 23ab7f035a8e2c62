"""One module (or package) per imitation method; ``config/methods.yaml`` names each one."""
