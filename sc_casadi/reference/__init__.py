"""Independent references: the exact elastica and the studies that compare the model with it."""
