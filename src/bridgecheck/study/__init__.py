"""Studies that rerun published work: the seed paper (``paper``) and its element-size study."""
