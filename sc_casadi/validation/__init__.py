"""The paper's figures and validation studies (``sc-casadi paper``), outside the core
import path."""
