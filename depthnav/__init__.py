"""depthnav."""
