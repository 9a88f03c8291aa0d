footfall_add_module(planning DEPENDS core)
