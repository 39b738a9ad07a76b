"""Figures (matplotlib, headless): energy fields and, from other modules, metrics and plans."""

from cagekit.plotting.field import field_figure, plot_field, save_field_figure
from cagekit.plotting.layers import draw_energy, draw_free, draw_gradient, draw_hand, draw_object, draw_palm
from cagekit.energy.basins import escape_level, held_mask, input_index_for, settle, settle_pose

__all__ = ["draw_energy", "draw_free", "draw_gradient", "draw_hand", "draw_object", "draw_palm", "escape_level",
           "field_figure", "held_mask", "input_index_for", "plot_field", "save_field_figure", "settle",
           "settle_pose"]
