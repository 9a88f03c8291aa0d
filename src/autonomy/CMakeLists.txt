footfall_add_module(autonomy DEPENDS core fusion terrain planning)
