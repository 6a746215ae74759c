"""What happens to a submission before it runs: reading, sanitizing, instrumenting."""
