"""Closed form: a design evaluated along a task (Section III), motor work, realizability and
validity."""
