#ifndef STM32F4_REGS_H
#define STM32F4_REGS_H

/* The STM32F405/407 register blocks the drivers use, laid out as in RM0090 (Rev 11), and the
 * bit names they touch. Only what the drivers use is named here; everything else is padding.
 * A driver takes a pointer to one of these blocks: the image passes the peripheral's address
 * (below), a host test passes a register model (tests/stm32/). */

#include <stddef.h>
#include <stdint.h>

/* ---- DAC, RM0090 section 14.5 (base 0x40007400) ---------------------------------------- */

typedef struct stm32f4_dac_regs {
    volatile uint32_t CR;      /* 0x00 control */
    volatile uint32_t SWTRIGR; /* 0x04 software trigger (unused: no trigger) */
    volatile uint32_t DHR12R1; /* 0x08 channel 1, 12-bit right-aligned data holding */
    volatile uint32_t DHR12L1; /* 0x0C */
    volatile uint32_t DHR8R1;  /* 0x10 */
    volatile uint32_t DHR12R2; /* 0x14 channel 2, 12-bit right-aligned data holding */
    volatile uint32_t DHR12L2; /* 0x18 */
    volatile uint32_t DHR8R2;  /* 0x1C */
    volatile uint32_t DHR12RD; /* 0x20 */
    volatile uint32_t DHR12LD; /* 0x24 */
    volatile uint32_t DHR8RD;  /* 0x28 */
    volatile uint32_t DOR1;    /* 0x2C channel 1 data output (read-only) */
    volatile uint32_t DOR2;    /* 0x30 channel 2 data output (read-only) */
    volatile uint32_t SR;      /* 0x34 status */
} stm32f4_dac_regs;

_Static_assert(offsetof(stm32f4_dac_regs, DOR1) == 0x2C, "DAC_DOR1 offset");

#define STM32F4_DAC_BASE 0x40007400u

/* DAC_CR: channel 1 in bits 15:0, channel 2 the same bits shifted by 16. */
#define STM32F4_DAC_CR_EN1 (1u << 0)   /* channel enable */
#define STM32F4_DAC_CR_BOFF1 (1u << 1) /* 1: output buffer disabled */
#define STM32F4_DAC_CR_TEN1 (1u << 2)  /* trigger enable */
#define STM32F4_DAC_CR_CH2_SHIFT 16u
#define STM32F4_DAC_CR_CH1_MASK 0x3FFFu /* EN1..DMAUDRIE1: every channel 1 field */
#define STM32F4_DAC_DATA_MASK 0xFFFu    /* 12 bits */

/* ---- General-purpose timers TIM2..TIM5, RM0090 section 18.4 ------------------------------ */

typedef struct stm32f4_tim_regs {
    volatile uint32_t CR1;   /* 0x00 */
    volatile uint32_t CR2;   /* 0x04 */
    volatile uint32_t SMCR;  /* 0x08 slave mode control */
    volatile uint32_t DIER;  /* 0x0C */
    volatile uint32_t SR;    /* 0x10 */
    volatile uint32_t EGR;   /* 0x14 */
    volatile uint32_t CCMR1; /* 0x18 capture/compare mode 1 */
    volatile uint32_t CCMR2; /* 0x1C */
    volatile uint32_t CCER;  /* 0x20 capture/compare enable */
    volatile uint32_t CNT;   /* 0x24 counter */
    volatile uint32_t PSC;   /* 0x28 prescaler */
    volatile uint32_t ARR;   /* 0x2C auto-reload */
} stm32f4_tim_regs;

_Static_assert(offsetof(stm32f4_tim_regs, CNT) == 0x24, "TIMx_CNT offset");

#define STM32F4_TIM2_BASE 0x40000000u
#define STM32F4_TIM3_BASE 0x40000400u
#define STM32F4_TIM4_BASE 0x40000800u
#define STM32F4_TIM5_BASE 0x40000C00u

#define STM32F4_TIM_CR1_CEN (1u << 0)
#define STM32F4_TIM_SMCR_SMS_MASK 0x7u
#define STM32F4_TIM_SMCR_SMS_ENCODER3 0x3u /* encoder mode 3: count on TI1 and TI2 edges */
#define STM32F4_TIM_CCMR1_CC1S_TI1 (1u << 0) /* CC1S = 01: IC1 on TI1 */
#define STM32F4_TIM_CCMR1_IC1F_SHIFT 4u
#define STM32F4_TIM_CCMR1_CC2S_TI2 (1u << 8) /* CC2S = 01: IC2 on TI2 */
#define STM32F4_TIM_CCMR1_IC2F_SHIFT 12u
#define STM32F4_TIM_CCER_CC1P (1u << 1) /* TI1 inverted */
#define STM32F4_TIM_CCER_CC2P (1u << 5)

/* ---- bxCAN, RM0090 section 32.9 (CAN1 0x40006400, CAN2 0x40006800) ----------------------- */

typedef struct stm32f4_can_tx_mailbox {
    volatile uint32_t TIR;  /* identifier, RTR, IDE, TXRQ */
    volatile uint32_t TDTR; /* DLC */
    volatile uint32_t TDLR; /* data bytes 0..3 */
    volatile uint32_t TDHR; /* data bytes 4..7 */
} stm32f4_can_tx_mailbox;

typedef struct stm32f4_can_rx_mailbox {
    volatile uint32_t RIR;  /* identifier, RTR, IDE */
    volatile uint32_t RDTR; /* DLC, filter match index */
    volatile uint32_t RDLR;
    volatile uint32_t RDHR;
} stm32f4_can_rx_mailbox;

typedef struct stm32f4_can_filter_bank {
    volatile uint32_t FR1;
    volatile uint32_t FR2;
} stm32f4_can_filter_bank;

#define STM32F4_CAN_FILTER_BANKS 28u

typedef struct stm32f4_can_regs {
    volatile uint32_t MCR;  /* 0x000 master control */
    volatile uint32_t MSR;  /* 0x004 master status */
    volatile uint32_t TSR;  /* 0x008 transmit status */
    volatile uint32_t RF0R; /* 0x00C receive FIFO 0 */
    volatile uint32_t RF1R; /* 0x010 receive FIFO 1 */
    volatile uint32_t IER;  /* 0x014 interrupt enable */
    volatile uint32_t ESR;  /* 0x018 error status */
    volatile uint32_t BTR;  /* 0x01C bit timing */
    uint32_t reserved0[88]; /* 0x020..0x17F */
    stm32f4_can_tx_mailbox tx[3]; /* 0x180..0x1AF */
    stm32f4_can_rx_mailbox rx[2]; /* 0x1B0..0x1CF, FIFO0 and FIFO1 output mailboxes */
    uint32_t reserved1[12];       /* 0x1D0..0x1FF */
    /* The filters exist in CAN1's block only; CAN2 uses CAN1's (banks from FMR.CAN2SB on). */
    volatile uint32_t FMR;   /* 0x200 filter master */
    volatile uint32_t FM1R;  /* 0x204 filter mode: 1 = identifier list */
    uint32_t reserved2;      /* 0x208 */
    volatile uint32_t FS1R;  /* 0x20C filter scale: 1 = 32-bit */
    uint32_t reserved3;      /* 0x210 */
    volatile uint32_t FFA1R; /* 0x214 filter FIFO assignment: 1 = FIFO1 */
    uint32_t reserved4;      /* 0x218 */
    volatile uint32_t FA1R;  /* 0x21C filter activation */
    uint32_t reserved5[8];   /* 0x220..0x23F */
    stm32f4_can_filter_bank bank[STM32F4_CAN_FILTER_BANKS]; /* 0x240..0x31F */
} stm32f4_can_regs;

/* The layout must match RM0090's offsets exactly (section 32.9, the register map). */
_Static_assert(offsetof(stm32f4_can_regs, BTR) == 0x01C, "CAN_BTR offset");
_Static_assert(offsetof(stm32f4_can_regs, tx) == 0x180, "CAN_TI0R offset");
_Static_assert(offsetof(stm32f4_can_regs, rx) == 0x1B0, "CAN_RI0R offset");
_Static_assert(offsetof(stm32f4_can_regs, FMR) == 0x200, "CAN_FMR offset");
_Static_assert(offsetof(stm32f4_can_regs, FA1R) == 0x21C, "CAN_FA1R offset");
_Static_assert(offsetof(stm32f4_can_regs, bank) == 0x240, "CAN_F0R1 offset");

#define STM32F4_CAN1_BASE 0x40006400u
#define STM32F4_CAN2_BASE 0x40006800u

/* CAN_MCR */
#define STM32F4_CAN_MCR_INRQ (1u << 0)  /* request initialization mode */
#define STM32F4_CAN_MCR_SLEEP (1u << 1) /* request sleep mode (set at reset) */
#define STM32F4_CAN_MCR_TXFP (1u << 2)  /* transmit in request order, not identifier order */
#define STM32F4_CAN_MCR_RFLM (1u << 3)  /* 1: a full FIFO drops the new frame */
#define STM32F4_CAN_MCR_NART (1u << 4)  /* no automatic retransmission */
#define STM32F4_CAN_MCR_AWUM (1u << 5)
#define STM32F4_CAN_MCR_ABOM (1u << 6)  /* automatic bus-off management */
#define STM32F4_CAN_MCR_TTCM (1u << 7)
#define STM32F4_CAN_MCR_DBF (1u << 16) /* freeze in debug (set at reset, kept) */
/* CAN_MSR */
#define STM32F4_CAN_MSR_INAK (1u << 0) /* in initialization mode */
#define STM32F4_CAN_MSR_SLAK (1u << 1) /* in sleep mode */
/* CAN_TSR: mailbox m's request-completed bits are at 8 m. */
#define STM32F4_CAN_TSR_RQCP0 (1u << 0)
#define STM32F4_CAN_TSR_TXOK0 (1u << 1)
#define STM32F4_CAN_TSR_ALST0 (1u << 2)
#define STM32F4_CAN_TSR_TERR0 (1u << 3)
#define STM32F4_CAN_TSR_ABRQ0 (1u << 7)
#define STM32F4_CAN_TSR_MAILBOX_SHIFT(m) (8u * (m))
#define STM32F4_CAN_TSR_CODE_SHIFT 24u
#define STM32F4_CAN_TSR_CODE_MASK (3u << 24) /* the next empty mailbox */
#define STM32F4_CAN_TSR_TME0 (1u << 26)      /* mailbox 0 empty; TME1, TME2 follow */
#define STM32F4_CAN_TSR_TME_ALL (7u << 26)
/* CAN_RFxR */
#define STM32F4_CAN_RFR_FMP_MASK 3u    /* frames pending, 0..3 */
#define STM32F4_CAN_RFR_FULL (1u << 3) /* rc_w1 */
#define STM32F4_CAN_RFR_FOVR (1u << 4) /* overrun, rc_w1 */
#define STM32F4_CAN_RFR_RFOM (1u << 5) /* release the output mailbox */
/* CAN_IER */
#define STM32F4_CAN_IER_TMEIE (1u << 0)
#define STM32F4_CAN_IER_FMPIE0 (1u << 1)
#define STM32F4_CAN_IER_FMPIE1 (1u << 4)
/* CAN_ESR */
#define STM32F4_CAN_ESR_EWGF (1u << 0) /* error warning: TEC or REC >= 96 */
#define STM32F4_CAN_ESR_EPVF (1u << 1) /* error passive: TEC or REC > 127 */
#define STM32F4_CAN_ESR_BOFF (1u << 2) /* bus-off: TEC > 255 */
#define STM32F4_CAN_ESR_LEC_SHIFT 4u
#define STM32F4_CAN_ESR_LEC_MASK (7u << 4)
#define STM32F4_CAN_ESR_TEC_SHIFT 16u
#define STM32F4_CAN_ESR_REC_SHIFT 24u
/* Last error codes (ESR.LEC) */
#define STM32F4_CAN_LEC_NONE 0u
#define STM32F4_CAN_LEC_STUFF 1u
#define STM32F4_CAN_LEC_FORM 2u
#define STM32F4_CAN_LEC_ACK 3u
#define STM32F4_CAN_LEC_BIT_RECESSIVE 4u
#define STM32F4_CAN_LEC_BIT_DOMINANT 5u
#define STM32F4_CAN_LEC_CRC 6u
#define STM32F4_CAN_LEC_SOFTWARE 7u /* written by software to see whether a new one comes */
/* CAN_BTR */
#define STM32F4_CAN_BTR_BRP_SHIFT 0u  /* prescaler - 1, 10 bits */
#define STM32F4_CAN_BTR_TS1_SHIFT 16u /* time segment 1 - 1, 4 bits */
#define STM32F4_CAN_BTR_TS2_SHIFT 20u /* time segment 2 - 1, 3 bits */
#define STM32F4_CAN_BTR_SJW_SHIFT 24u /* resynchronization jump width - 1, 2 bits */
/* CAN_TIxR / CAN_RIxR */
#define STM32F4_CAN_TIR_TXRQ (1u << 0)
#define STM32F4_CAN_IR_RTR (1u << 1)
#define STM32F4_CAN_IR_IDE (1u << 2)
#define STM32F4_CAN_IR_EXID_SHIFT 3u  /* the 29-bit identifier, with IDE */
#define STM32F4_CAN_IR_STID_SHIFT 21u /* the 11-bit identifier */
#define STM32F4_CAN_DTR_DLC_MASK 0xFu
/* CAN_FMR */
#define STM32F4_CAN_FMR_FINIT (1u << 0) /* filter initialization mode */
#define STM32F4_CAN_FMR_CAN2SB_SHIFT 8u /* first bank of CAN2 (6 bits) */
#define STM32F4_CAN_FMR_CAN2SB_MASK (0x3Fu << 8)
/* A 16-bit filter entry: STID in bits 15:5, RTR bit 4, IDE bit 3, EXID[17:15] bits 2:0. */
#define STM32F4_CAN_F16_STID_SHIFT 5u
#define STM32F4_CAN_F16_RTR (1u << 4)
#define STM32F4_CAN_F16_IDE (1u << 3)

/* ---- Flash interface, RM0090 section 3.9 (base 0x40023C00) ------------------------------ */

typedef struct stm32f4_flash_regs {
    volatile uint32_t ACR;     /* 0x00 access control (latency, caches: the port's clock) */
    volatile uint32_t KEYR;    /* 0x04 key: KEY1 then KEY2 unlocks CR */
    volatile uint32_t OPTKEYR; /* 0x08 */
    volatile uint32_t SR;      /* 0x0C status */
    volatile uint32_t CR;      /* 0x10 control */
    volatile uint32_t OPTCR;   /* 0x14 */
} stm32f4_flash_regs;

_Static_assert(offsetof(stm32f4_flash_regs, CR) == 0x10, "FLASH_CR offset");

#define STM32F4_FLASH_REGS_BASE 0x40023C00u
#define STM32F4_FLASH_MEMORY_BASE 0x08000000u
#define STM32F4_FLASH_KEY1 0x45670123u
#define STM32F4_FLASH_KEY2 0xCDEF89ABu
#define STM32F4_FLASH_SR_EOP (1u << 0)
#define STM32F4_FLASH_SR_OPERR (1u << 1)
#define STM32F4_FLASH_SR_WRPERR (1u << 4)
#define STM32F4_FLASH_SR_PGAERR (1u << 5)
#define STM32F4_FLASH_SR_PGPERR (1u << 6)
#define STM32F4_FLASH_SR_PGSERR (1u << 7)
#define STM32F4_FLASH_SR_BSY (1u << 16)
#define STM32F4_FLASH_SR_ERRORS 0xF2u /* PGSERR, PGPERR, PGAERR, WRPERR, OPERR */
#define STM32F4_FLASH_ACR_ICEN (1u << 9)
#define STM32F4_FLASH_ACR_DCEN (1u << 10)
#define STM32F4_FLASH_ACR_ICRST (1u << 11)
#define STM32F4_FLASH_ACR_DCRST (1u << 12)
#define STM32F4_FLASH_CR_PG (1u << 0)
#define STM32F4_FLASH_CR_SER (1u << 1)
#define STM32F4_FLASH_CR_SNB_SHIFT 3u /* sector number, bits 6:3 */
#define STM32F4_FLASH_CR_PSIZE_X8 (0u << 8)
#define STM32F4_FLASH_CR_PSIZE_X32 (2u << 8)
#define STM32F4_FLASH_CR_STRT (1u << 16)
#define STM32F4_FLASH_CR_LOCK (1u << 31)

#endif
