footfall_add_module(sim DEPENDS core)
