"""skilldsl: humanoid robot skills as text."""
