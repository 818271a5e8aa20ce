"""Closed-form attitude reference of the paper (Sections 2 to 5), vectorised over batches."""
