# fusion.integrator. The decision core (no DDS, no clock) is tested rule by rule by
# unit_fusion_integrator.
beckon_plugin_core(fusion_integrator_core SOURCES integrator.cpp LIBRARIES beckon::geometry)
beckon_add_plugin(fusion_integrator SOURCES fusion_integrator.cpp LIBRARIES fusion_integrator_core)
