footfall_add_module(eval DEPENDS core)
