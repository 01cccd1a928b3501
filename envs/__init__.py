"""Gymnasium environments built on se2sim (world + motion); se2sim never imports them.

No environment is registered yet: the pose-reaching environments come with their own issue.
"""
