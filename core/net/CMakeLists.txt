target_sources(swan_core PRIVATE http_client.cc)
