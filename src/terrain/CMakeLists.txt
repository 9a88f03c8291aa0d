footfall_add_module(terrain DEPENDS core)
