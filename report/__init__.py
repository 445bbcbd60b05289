"""Mission reports: a timeline of what the tree ran, and an HTML page a person can read."""
