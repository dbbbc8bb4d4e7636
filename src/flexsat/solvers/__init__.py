"""Solution procedures (theory §14): Newton's method, load stepping, time stepping."""
