"""Solution procedures (theory §11): Newton's method, load stepping, time stepping."""
