"""Numerical truth for prioritised pointing problems: IPOPT, a convex bound and sampling."""
