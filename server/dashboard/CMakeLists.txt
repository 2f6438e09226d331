# The web dashboard: sessions, pages and the JSON routes the pages read, beside the gRPC API.
add_library(craterd_dashboard STATIC access.cpp api_routes.cpp dashboard_server.cpp
  elastic_pool.cpp event_json_cache.cpp event_stream.cpp live_status.cpp metrics.cpp
  page_routes.cpp responses.cpp sessions.cpp static_pages.cpp study_routes.cpp views.cpp)
target_include_directories(craterd_dashboard PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(craterd_dashboard PUBLIC craterd_studies craterd_jobs craterd_store
  craterd_config_proto crater_grpc_proto crater_spec crater_httplib)
target_compile_options(craterd_dashboard PRIVATE ${CRATER_WARNINGS})

# The dashboard's pages: copied next to the build tree's craterd as they are installed next to
# the installed one (../share/crater/dashboard from craterd's directory), so both find them
# without configuration.
file(GLOB CRATER_DASHBOARD_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/static/*)
set(CRATER_DASHBOARD_BUILD_DIR ${PROJECT_BINARY_DIR}/share/crater/dashboard)
add_custom_target(craterd_dashboard_pages ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CRATER_DASHBOARD_BUILD_DIR}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CRATER_DASHBOARD_FILES} ${CRATER_DASHBOARD_BUILD_DIR}
  DEPENDS ${CRATER_DASHBOARD_FILES}
  COMMENT "Copying the dashboard pages")
install(FILES ${CRATER_DASHBOARD_FILES} DESTINATION share/crater/dashboard)
