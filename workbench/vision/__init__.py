"""Machine vision on the cell's camera images (one module per technique, e.g. ``template``)."""
