"""signworld grid: workspace rasterisation and grid path planning (paper, section 6)."""
