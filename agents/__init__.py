"""Scripted controllers (static decoupling, dynamic decoupling, Lyapunov) with SB3's ``predict`` interface."""
