/*
 * The FMU state is a byte copy of ModelSnapshot: the model keeps everything
 * (parameters, states, sensor memory, both noise generators, the warm starts
 * of its algebraic loops) in plain data without pointers, so a copy restores
 * it bit-identically. Serialized, the copy gets a header with a magic number,
 * its size and an FNV-1a checksum, so data of another FMU, of another build
 * (another size) or damaged in transit is refused instead of loaded.
 */
#include <stdlib.h>
#include <string.h>

#include "fmustate.h"

#define SERIAL_MAGIC 0x53415846u /* "SAXF" */

typedef struct {
    unsigned int magic;
    unsigned int size;
    unsigned int checksum;
    unsigned int reserved;
} SerialHeader;

static unsigned int fnv1a(const unsigned char *p, size_t n)
{
    unsigned int h = 2166136261u;
    size_t i;
    for (i = 0; i < n; i++) { h ^= p[i]; h *= 16777619u; }
    return h;
}

/* *state, allocated if it is NULL (fmi2GetFMUstate may be handed a previous one to overwrite) */
static ModelSnapshot *snapshot_of(ModelInstance *comp, fmi2FMUstate *state, const char *f)
{
    if (!*state) {
        *state = malloc(sizeof(ModelSnapshot));
        if (!*state) logError(comp, "%s: out of memory", f);
    }
    return (ModelSnapshot *)*state;
}

fmi2Status fmustate_get(ModelInstance *comp, fmi2FMUstate *state)
{
    ModelSnapshot *snap = snapshot_of(comp, state, "fmi2GetFMUstate");
    if (!snap) return fmi2Error;
    memcpy(snap, &comp->s, sizeof(ModelSnapshot));
    return fmi2OK;
}

fmi2Status fmustate_set(ModelInstance *comp, fmi2FMUstate state)
{
    const ModelSnapshot *snap = (const ModelSnapshot *)state;
    if (snap->isCoSimulation != comp->s.isCoSimulation) {
        logError(comp, "fmi2SetFMUstate: the state belongs to an instance of the other FMU type");
        comp->s.state = MS_Error;
        return fmi2Error;
    }
    memcpy(&comp->s, snap, sizeof(ModelSnapshot));
    return fmi2OK;
}

void fmustate_free(fmi2FMUstate *state)
{
    free(*state);
    *state = NULL;
}

size_t fmustate_serialized_size(void)
{
    return sizeof(SerialHeader) + sizeof(ModelSnapshot);
}

fmi2Status fmustate_serialize(ModelInstance *comp, fmi2FMUstate state, fmi2Byte out[], size_t size)
{
    SerialHeader h;
    if (size < fmustate_serialized_size()) {
        logError(comp, "fmi2SerializeFMUstate: buffer of %lu bytes, %lu needed",
                 (unsigned long)size, (unsigned long)fmustate_serialized_size());
        return fmi2Error;
    }
    h.magic = SERIAL_MAGIC;
    h.size = (unsigned int)sizeof(ModelSnapshot);
    h.checksum = fnv1a((const unsigned char *)state, sizeof(ModelSnapshot));
    h.reserved = 0;
    memcpy(out, &h, sizeof h);
    memcpy(out + sizeof h, state, sizeof(ModelSnapshot));
    return fmi2OK;
}

fmi2Status fmustate_deserialize(ModelInstance *comp, const fmi2Byte in[], size_t size, fmi2FMUstate *state)
{
    SerialHeader h;
    ModelSnapshot *snap;
    if (size < sizeof h) {
        logError(comp, "fmi2DeSerializeFMUstate: %lu bytes are not a state of this FMU", (unsigned long)size);
        return fmi2Error;
    }
    memcpy(&h, in, sizeof h);
    if (h.magic != SERIAL_MAGIC || h.size != sizeof(ModelSnapshot) ||
        size < sizeof h + sizeof(ModelSnapshot) ||
        fnv1a((const unsigned char *)in + sizeof h, sizeof(ModelSnapshot)) != h.checksum) {
        logError(comp, "fmi2DeSerializeFMUstate: the data is not a state of this FMU");
        return fmi2Error;
    }
    snap = snapshot_of(comp, state, "fmi2DeSerializeFMUstate");
    if (!snap) return fmi2Error;
    memcpy(snap, in + sizeof h, sizeof(ModelSnapshot));
    return fmi2OK;
}
