footfall_add_module(fusion DEPENDS core)
