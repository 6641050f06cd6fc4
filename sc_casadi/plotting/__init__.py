"""Figures: mechanism drawings and the plots of each analysis kind."""
